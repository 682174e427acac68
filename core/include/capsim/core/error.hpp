#pragma once
// The two kinds of check used throughout capsim (after MFEM's MFEM_VERIFY / MFEM_ASSERT):
//  - CAPSIM_VERIFY(cond, message) is always on. It guards what a user or a peer can get wrong (a case file,
//    a mesh, a message, a diverging run) and throws capsim::Error with the message and the place.
//  - CAPSIM_ASSERT(cond) guards internal invariants and compiles away in release builds.
// Messages are streamed, so they can carry values: CAPSIM_VERIFY(tau > 0.5, "tau = " << tau << " ...").
// Floating-point values are printed with 17 significant digits, enough to round-trip a double.

#include <cassert>
#include <source_location>
#include <sstream>
#include <stdexcept>
#include <string>

namespace capsim {

/// The one exception type of the project: a user-facing error whose what() names the problem, the
/// offending values and the place in the source where it was detected.
class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message)
        : std::runtime_error(message) {}
};

namespace detail {

/// An ostringstream set up for messages: full double precision.
class MessageStream {
public:
    MessageStream() { stream_.precision(17); }
    template <class T>
    MessageStream& operator<<(const T& value) {
        stream_ << value;
        return *this;
    }
    std::string str() const { return stream_.str(); }

private:
    std::ostringstream stream_;
};

[[noreturn]] void throw_error(const std::string& message, const std::source_location& where);

} // namespace detail

/// Throws capsim::Error with `message`, adding the source place.
[[noreturn]] inline void fail(const std::string& message,
                              const std::source_location& where = std::source_location::current()) {
    detail::throw_error(message, where);
}

} // namespace capsim

#define CAPSIM_VERIFY(cond, message)                                                                         \
    do {                                                                                                     \
        if (!(cond)) [[unlikely]] {                                                                          \
            ::capsim::detail::throw_error((::capsim::detail::MessageStream{} << message).str(),              \
                                          std::source_location::current());                                  \
        }                                                                                                    \
    } while (false)

#define CAPSIM_ASSERT(cond) assert(cond)
