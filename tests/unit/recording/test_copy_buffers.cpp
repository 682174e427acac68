// The buffers of the recording's copies (recording/src/copy_buffers.hpp): lent again once their owner lets
// them go, whichever thread does, and kept only up to their bound.
#include "../../../recording/src/copy_buffers.hpp"

#include <catch2/catch.hpp>

#include <thread>

using capsim::recording::detail::CopyBuffers;

TEST_CASE("a copy's buffer comes back and is lent again, its pages already touched") {
    const auto buffers =
        CopyBuffers::make(1000, 100, 20); // ten buffers of 100 bytes from the start (the bound)
    const std::byte* first = nullptr;
    {
        auto buffer = buffers->take(100);
        REQUIRE(buffer->size() == 100);
        first = buffer->data();
        std::thread writer([b = std::move(buffer)]() mutable { b.reset(); }); // freed by another thread
        writer.join();
    }
    // The last buffer returned is the first lent (a stack): the same memory, not the allocator's.
    CHECK(buffers->take(100)->data() == first);
    CHECK(buffers->take(60)->size() == 60); // a smaller array takes a larger buffer
}

TEST_CASE("the copies' buffers beyond the bound go back to the allocator") {
    const auto buffers = CopyBuffers::make(250, 100, 5); // two buffers from the start (the bound)
    std::vector<std::shared_ptr<std::vector<std::byte>>> lent;
    for (int i = 0; i < 5; ++i) {
        lent.push_back(buffers->take(100)); // two from the start, three new
    }
    std::vector<const std::byte*> addresses;
    for (const auto& b : lent) {
        addresses.push_back(b->data());
    }
    lent.clear(); // five come back; two are kept (250 bytes hold two of 100)
    auto a = buffers->take(100), b = buffers->take(100);
    CHECK(std::find(addresses.begin(), addresses.end(), a->data()) != addresses.end());
    CHECK(std::find(addresses.begin(), addresses.end(), b->data()) != addresses.end());
    CHECK(a->data() != b->data());
}

TEST_CASE("the copies' buffers at the start are as many as can be in flight, within the bound") {
    CHECK(CopyBuffers::make(1000, 100, 20)->kept() == 10); // the bound
    CHECK(CopyBuffers::make(1000, 100, 3)->kept() == 3);   // a short run, or a writer in the caller: 0
    CHECK(CopyBuffers::make(1000, 100, 0)->kept() == 0);
    CHECK(CopyBuffers::make(1000, 0, 20)->kept() == 0); // no nodes known
}
