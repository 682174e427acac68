#include "capsim/protocol/codec.hpp"

#include <catch2/catch.hpp>

#include <cstring>

using namespace capsim::protocol;

namespace {

std::vector<FrameView> views(const std::vector<Frame>& frames) {
    return {frames.begin(), frames.end()};
}

/// Copies of the frames' bytes, to take apart.
std::vector<Frame> copied(const std::vector<OutFrame>& frames) {
    std::vector<Frame> copies;
    for (const auto& f : frames) {
        copies.emplace_back(f.bytes().begin(), f.bytes().end());
    }
    return copies;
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
    const auto frames = copied(encode(in));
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
    const Message out = decode(views(copied(encode(m))));
    CHECK(out.array("nothing").rows() == 0);
    CHECK(out.attributes().empty());
}

TEST_CASE("encode lends the arrays' values instead of copying them") {
    const Message in = sample();
    const auto frames = encode(in);
    REQUIRE(frames.size() == 4);
    CHECK(frames[0].storage == nullptr); // the header and the attributes are written
    CHECK(frames[1].storage == nullptr);
    CHECK(frames[2].bytes().data() == in.array("forces").bytes().data());
    CHECK(frames[2].storage == in.array("forces").storage());
    CHECK(frames[3].bytes().data() == in.array("triangles").bytes().data());
}

TEST_CASE(
    "decode views a frame aligned for its values when given the frames' storage, and copies otherwise") {
    const Message in = sample();
    auto frames = std::make_shared<std::vector<Frame>>(copied(encode(in)));
    const auto list = views(*frames);

    const Message viewing = decode(list, {}, frames);
    CHECK(viewing.array("forces").bytes().data() == (*frames)[2].data());
    CHECK(viewing.array("forces").storage() == frames);
    const Message copying = decode(list); // no storage given: every array owns a copy
    CHECK(copying.array("forces").bytes().data() != (*frames)[2].data());

    // The same forces frame one byte into a buffer: not aligned for float64, so decode copies it.
    Frame shifted(1 + (*frames)[2].size());
    std::memcpy(shifted.data() + 1, (*frames)[2].data(), (*frames)[2].size());
    auto misaligned = list;
    misaligned[2] = FrameView(shifted).subspan(1);
    const Message copied_back = decode(misaligned, {}, frames);
    CHECK(copied_back.array("forces").bytes().data() != misaligned[2].data());
    const auto f = copied_back.f64("forces", 2, 3);
    const auto g = in.f64("forces", 2, 3);
    CHECK(std::memcmp(f.data(), g.data(), f.size_bytes()) == 0);
}

TEST_CASE("an array refuses storage not aligned for its values") {
    auto storage = std::make_shared<std::vector<double>>(4, 1.0);
    const auto bytes = std::as_bytes(std::span(*storage)).subspan(4, 16);
    CHECK_THROWS_WITH(Array("x", Dtype::float64, storage, bytes, 2, 1),
                      Catch::Contains("array 'x' lies at an address not aligned for its values"));
    CHECK(Array("x", Dtype::int32, storage, bytes, 2, 2).i32().size() == 4);
}

TEST_CASE("decode refuses malformed messages without trusting any length") {
    auto frames = copied(encode(sample()));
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

TEST_CASE("arrays placed in a shared half travel as offsets and decode to the same bits") {
    const Message in = sample();
    std::vector<std::byte> half(1024, std::byte{0xff});
    const auto frames = copied(encode(in, half));
    REQUIRE(frames.size() == 4);
    CHECK(frames[2].size() == 8); // the offsets, not the values
    CHECK(frames[3].size() == 8);
    // forces (48 bytes) at 0, triangles at the next 64-byte boundary.
    CHECK(std::memcmp(half.data(), in.array("forces").bytes().data(), 48) == 0);
    CHECK(std::memcmp(half.data() + 64, in.array("triangles").bytes().data(), 12) == 0);
    // Given the frames' storage too, arrays in the half are still copied (the next test's reason).
    const Message out = decode(views(frames), half, std::make_shared<int>(0));
    CHECK(out.attributes() == in.attributes());
    const auto f = out.f64("forces", 2, 3);
    CHECK(std::memcmp(f.data(), in.f64("forces", 2, 3).data(), f.size_bytes()) == 0);
    CHECK(out.array("triangles").i32()[1] == 1);
    // The values were copied out: the sender may write its next message into the half at once.
    std::fill(half.begin(), half.end(), std::byte{0});
    CHECK(out.f64("forces", 2, 3)[2] == 2.0);
}

TEST_CASE("arrays that do not all fit in the shared half go inline") {
    const Message in = sample();
    std::vector<std::byte> half(100); // both fit: the forces at 0, the triangles at 64 to 76
    std::vector<std::byte> small(40); // not even the forces
    const auto frames = copied(encode(in, small));
    CHECK(frames[2].size() == 48);
    CHECK(frames[3].size() == 12);
    const Message out = decode(views(frames), small); // inline arrays decode with or without a segment
    CHECK(out.f64("forces", 2, 3)[5] == 3.25);
    CHECK(decode(views(copied(encode(in, half))), half).array("triangles").i32()[2] == 2);
}

TEST_CASE("decode refuses an array in a shared segment that is not there or too short") {
    std::vector<std::byte> half(1024);
    auto frames = copied(encode(sample(), half));
    const std::size_t placement = header_fixed_bytes + 28; // the forces' descriptor
    SECTION("no segment agreed") {
        CHECK_THROWS_WITH(decode(views(frames)), Catch::Contains("array 'forces' lies in a shared segment, "
                                                                 "and none was agreed"));
    }
    SECTION("an offset past the end") {
        poke<std::uint64_t>(frames[2], 0, 1000);
        CHECK_THROWS_WITH(decode(views(frames), half),
                          Catch::Contains("array 'forces' of 2 x 3 values at offset 1000 reaches past the "
                                          "shared segment's 1024 bytes"));
    }
    SECTION("an offset that would wrap around") {
        poke<std::uint64_t>(frames[2], 0, ~std::uint64_t{0});
        CHECK_THROWS_WITH(decode(views(frames), half), Catch::Contains("reaches past"));
    }
    SECTION("a frame that is not an offset") {
        frames[2].resize(48);
        CHECK_THROWS_WITH(decode(views(frames), half), Catch::Contains("its frame has 48 bytes instead of an "
                                                                       "8-byte offset"));
    }
    SECTION("an unknown placement") {
        poke<std::uint32_t>(frames[0], placement, 5);
        CHECK_THROWS_WITH(decode(views(frames), half),
                          Catch::Contains("array 'forces' has unknown placement 5"));
    }
}
