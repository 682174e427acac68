#include "capsim/protocol/codec.hpp"

#include <catch2/catch.hpp>

#include <cstring>

using namespace capsim::protocol;

namespace {

std::vector<FrameView> views(const std::vector<Frame>& frames) {
    return {frames.begin(), frames.end()};
}

Message sample() {
    Message m(MessageType::step_reply, 1234, 1234.0);
    m.set("energy", 1.5e-3).set("solver", "capsim-membrane");
    const std::vector<double> forces{0.5, -1.0, 2.0, 1e-300, -0.0, 3.25};
    const std::vector<std::int32_t> triangles{0, 1, 2};
    m.add_f64("forces", forces, 3).add_i32("triangles", triangles, 3);
    return m;
}

template <class T>
void poke(Frame& frame, std::size_t offset, T value) {
    std::memcpy(frame.data() + offset, &value, sizeof value);
}

} // namespace

TEST_CASE("encode and decode round-trip every field bit for bit") {
    const Message in = sample();
    const auto frames = encode(in);
    REQUIRE(frames.size() == 4);
    CHECK(frames[0].size() == header_fixed_bytes + 2 * array_descriptor_bytes);
    const Message out = decode(views(frames));
    CHECK(out.type() == MessageType::step_reply);
    CHECK(out.step() == 1234);
    CHECK(out.time() == 1234.0);
    CHECK(out.attributes() == in.attributes());
    REQUIRE(out.arrays().size() == 2);
    const auto f = out.f64("forces", 2, 3);
    const auto g = in.f64("forces", 2, 3);
    CHECK(std::memcmp(f.data(), g.data(), f.size_bytes()) == 0);
    CHECK(out.array("triangles").i32()[2] == 2);
}

TEST_CASE("an empty array and an empty attribute set are valid") {
    Message m(MessageType::shutdown);
    m.add_f64("nothing", std::span<const double>{}, 3);
    const Message out = decode(views(encode(m)));
    CHECK(out.array("nothing").rows() == 0);
    CHECK(out.attributes().empty());
}

TEST_CASE("decode refuses malformed messages without trusting any length") {
    auto frames = encode(sample());
    auto refuse = [](std::vector<Frame> f, const std::string& why) {
        CHECK_THROWS_WITH(decode(views(f)), Catch::Contains(why));
    };

    SECTION("no frames") {
        CHECK_THROWS_WITH(decode({}), Catch::Contains("no frames"));
    }
    SECTION("wrong magic") {
        frames[0][0] = std::byte{'X'};
        refuse(frames, "does not start with 'CPSM'");
    }
    SECTION("another protocol version names both") {
        poke<std::uint16_t>(frames[0], 4, 7);
        refuse(frames, "peer speaks capsim protocol version 7, this program speaks version 1");
    }
    SECTION("truncated header") {
        frames[0].resize(20);
        refuse(frames, "header of 20 bytes");
    }
    SECTION("unknown type") {
        poke<std::uint16_t>(frames[0], 6, 99);
        refuse(frames, "unknown message type 99");
    }
    SECTION("more arrays declared than descriptors") {
        poke<std::uint32_t>(frames[0], 24, 3);
        refuse(frames, "for 3 arrays");
    }
    SECTION("absurd array count") {
        poke<std::uint32_t>(frames[0], 24, 100000);
        refuse(frames, "100000 arrays declared");
    }
    SECTION("a missing data frame") {
        frames.pop_back();
        refuse(frames, "3 frames for 2 arrays");
    }
    SECTION("a truncated data frame") {
        frames[2].resize(40);
        refuse(frames, "array 'forces' declares 2 x 3 values of 8 bytes, its frame has 40 bytes");
    }
    SECTION("an oversized data frame") {
        frames[2].resize(4096);
        refuse(frames, "its frame has 4096 bytes");
    }
    SECTION("huge declared dimensions with a small frame") {
        poke<std::uint32_t>(frames[0], header_fixed_bytes + 20, 0xffffffffu);
        poke<std::uint32_t>(frames[0], header_fixed_bytes + 24, 0xffffffffu);
        refuse(frames, "declares 4294967295 x 4294967295 values"); // refused before any allocation
    }
    SECTION("unknown dtype") {
        poke<std::uint32_t>(frames[0], header_fixed_bytes + 16, 9);
        refuse(frames, "unknown dtype 9");
    }
    SECTION("unterminated array name") {
        std::memset(frames[0].data() + header_fixed_bytes, 'a', 16);
        refuse(frames, "not NUL-terminated");
    }
    SECTION("attribute frame size differs from the header") {
        frames[1].push_back(std::byte{'x'});
        refuse(frames, "attribute frame of");
    }
    SECTION("attribute line without '='") {
        const std::string text = "energy\n";
        frames[1].assign(reinterpret_cast<const std::byte*>(text.data()),
                         reinterpret_cast<const std::byte*>(text.data()) + text.size());
        poke<std::uint32_t>(frames[0], 28, static_cast<std::uint32_t>(text.size()));
        refuse(frames, "has no '='");
    }
    SECTION("attribute frame without final newline") {
        frames[1].pop_back();
        poke<std::uint32_t>(frames[0], 28, static_cast<std::uint32_t>(frames[1].size()));
        refuse(frames, "does not end with a newline");
    }
}
