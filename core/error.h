#pragma once

// Errors: contract violations and bad input throw d3p::Error with a message that
// names the file, the field and the offending value. Expected failures (too few
// views, no convergence) are not errors: they come back as std::optional or in a
// summary's `message`.

#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace d3p {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Builds the message "<source>: <field>: <what> (got <value>)"; any part may be empty.
std::string FormatInputError(std::string_view source, std::string_view field, std::string_view what,
                             std::string_view value = {});

// Throws d3p::Error with FormatInputError's message.
[[noreturn]] void ThrowInputError(std::string_view source, std::string_view field,
                                  std::string_view what, std::string_view value = {});

// Shortest text that reads back as the same double ("nan", "inf" spelled out).
std::string FormatDouble(double value);

namespace internal {
[[noreturn]] void ThrowCheckFailure(const char* file, int line, const char* condition,
                                    const std::string& message);
}  // namespace internal

}  // namespace d3p

// D3P_CHECK(cond) << "context";  throws d3p::Error when cond is false.
#define D3P_CHECK(condition)                                                   \
  if (condition) {                                                             \
  } else                                                                       \
    ::d3p::internal::CheckMessage(__FILE__, __LINE__, #condition).stream()

namespace d3p::internal {
class CheckMessage {
 public:
  CheckMessage(const char* file, int line, const char* condition)
      : file_(file), line_(line), condition_(condition) {}
  CheckMessage(const CheckMessage&) = delete;
  CheckMessage& operator=(const CheckMessage&) = delete;
  [[noreturn]] ~CheckMessage() noexcept(false) {
    ThrowCheckFailure(file_, line_, condition_, stream_.str());
  }
  std::ostringstream& stream() { return stream_; }

 private:
  const char* file_;
  int line_;
  const char* condition_;
  std::ostringstream stream_;
};
}  // namespace d3p::internal
