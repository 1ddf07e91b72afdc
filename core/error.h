#pragma once

// Errors. Whatever a user can cause through a file, an option or a model
// (a file that does not parse, options out of range, sizes that do not
// match, a mesh too dense for a table) throws d3p::Error with a message that
// names the file, the field and the offending value; D3P_REQUIRE is the
// macro for it. A broken internal invariant, which only a bug in d3p can
// cause (a file committed twice, the built-in skeleton's DOF count), throws
// d3p::InternalError with the file and line; D3P_CHECK is the macro for it. The CLI exits with 1
// for the first and 3 for the second. Expected failures (too few views, no convergence) are
// neither: they come back as std::optional or in a summary's `message`.

#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace d3p {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A bug: an internal invariant that failed. Not a d3p::Error, so that code
// which handles bad input does not swallow it.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// Builds the message "<source>: <field>: <what> (got <value>)"; any part may
// be empty. Every part is shown through VisibleText.
std::string FormatInputError(std::string_view source, std::string_view field, std::string_view what,
                             std::string_view value = {});

// Throws d3p::Error with FormatInputError's message.
[[noreturn]] void ThrowInputError(std::string_view source, std::string_view field,
                                  std::string_view what, std::string_view value = {});

// The system's text for an errno value (thread-safe), e.g. "No space left on device".
std::string SystemErrorText(int error_number);

// `text` with what a terminal would not show made visible: control
// characters, the byte-order mark and zero-width or non-breaking spaces as
// \u{FEFF}-style escapes, bytes that are not UTF-8 as \xNN.
std::string VisibleText(std::string_view text);

// Shortest text that reads back as the same double ("nan", "inf" spelled out).
std::string FormatDouble(double value);

namespace internal {
enum class CheckKind { kRequire, kInvariant };
[[noreturn]] void ThrowCheckFailure(CheckKind kind, const char* file, int line,
                                    const char* condition, const std::string& message);
}  // namespace internal

}  // namespace d3p

// D3P_REQUIRE(cond) << "context";  bad input or a broken contract: throws
// d3p::Error when cond is false.
#define D3P_REQUIRE(condition) D3P_CHECK_WITH_KIND_(kRequire, condition)
// D3P_CHECK(cond) << "context";  an internal invariant: throws
// d3p::InternalError (with file:line) when cond is false.
#define D3P_CHECK(condition) D3P_CHECK_WITH_KIND_(kInvariant, condition)

#define D3P_CHECK_WITH_KIND_(kind, condition)                                           \
  if (condition) {                                                                      \
  } else                                                                                \
    ::d3p::internal::CheckMessage(::d3p::internal::CheckKind::kind, __FILE__, __LINE__, \
                                  #condition)                                           \
        .stream()

namespace d3p::internal {
class CheckMessage {
 public:
  CheckMessage(CheckKind kind, const char* file, int line, const char* condition)
      : kind_(kind), file_(file), line_(line), condition_(condition) {}
  CheckMessage(const CheckMessage&) = delete;
  CheckMessage& operator=(const CheckMessage&) = delete;
  [[noreturn]] ~CheckMessage() noexcept(false) {
    ThrowCheckFailure(kind_, file_, line_, condition_, stream_.str());
  }
  std::ostringstream& stream() { return stream_; }

 private:
  CheckKind kind_;
  const char* file_;
  int line_;
  const char* condition_;
  std::ostringstream stream_;
};
}  // namespace d3p::internal
