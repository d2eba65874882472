// Status and StatusOr<T>: how every posecast module reports an expected failure.
//
// A failure carries a code and a message that names the file, line or key and what was
// expected, e.g. "clip.bvh:812: expected 96 channel values, found 95". Programmer errors are
// not reported this way: they are checked preconditions (POSECAST_CHECK) that abort loudly.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>

namespace posecast {

/// Broad class of a failure; the message says the rest.
enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  ///< a value out of range, an unknown key, a malformed file
  kNotFound,         ///< a missing file, joint or key
  kIoError,          ///< the operating system refused a read or a write
  kUnsupported,      ///< a valid request this build cannot serve (format, ABI version)
  kInternal,         ///< a third-party library failed in an unexpected way
  kNoPerson,         ///< an estimate's input holds no person (an empty or implausible cloud)
};

/// Returns a short lowercase name of a code, e.g. "invalid argument".
const char* StatusCodeName(StatusCode code);

/// The outcome of an operation that can fail for reasons outside the programmer's control.
class [[nodiscard]] Status {
 public:
  /// Constructs success.
  Status() = default;
  /// Constructs a failure (or success when code is kOk, in which case message is ignored).
  Status(StatusCode code, std::string message)
      : code_(code), message_(code == StatusCode::kOk ? std::string() : std::move(message)) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  /// The message without the code, e.g. "walk.bvh:12: expected '{'".
  const std::string& message() const { return message_; }
  /// "OK" or "<code name>: <message>".
  std::string ToString() const;

  /// Returns a copy whose message is prefixed with context, e.g. WithContext("scenario.yaml").
  Status WithContext(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

/// Shorthands for the common failures.
inline Status InvalidArgumentError(std::string m) {
  return Status(StatusCode::kInvalidArgument, std::move(m));
}
inline Status NotFoundError(std::string m) { return Status(StatusCode::kNotFound, std::move(m)); }
inline Status IoError(std::string m) { return Status(StatusCode::kIoError, std::move(m)); }
inline Status UnsupportedError(std::string m) {
  return Status(StatusCode::kUnsupported, std::move(m));
}
inline Status InternalError(std::string m) { return Status(StatusCode::kInternal, std::move(m)); }
inline Status NoPersonError(std::string m) { return Status(StatusCode::kNoPerson, std::move(m)); }

/// Either a value of type T or a failed Status.
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  /// Implicit from a failed status; constructing from an OK status is a programmer error.
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT(runtime/explicit)
    if (status_.ok()) {
      std::fprintf(stderr, "posecast: StatusOr constructed from an OK status without a value\n");
      std::abort();
    }
  }
  /// Implicit from a value.
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT(runtime/explicit)

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  /// The value; calling these on a failure is a programmer error and aborts.
  const T& value() const& { return CheckedValue(); }
  T& value() & { return CheckedValue(); }
  T&& value() && { return std::move(CheckedValue()); }
  const T& operator*() const& { return CheckedValue(); }
  T& operator*() & { return CheckedValue(); }
  const T* operator->() const { return &CheckedValue(); }
  T* operator->() { return &CheckedValue(); }

 private:
  T& CheckedValue() const {
    if (!value_) {
      std::fprintf(stderr, "posecast: value() of a failed StatusOr: %s\n",
                   status_.ToString().c_str());
      std::abort();
    }
    return const_cast<T&>(*value_);
  }

  Status status_;
  std::optional<T> value_;
};

}  // namespace posecast

/// Returns the status from the enclosing function when it is not OK.
#define POSECAST_RETURN_IF_ERROR(expr)                   \
  do {                                                   \
    ::posecast::Status posecast_status_ = (expr);        \
    if (!posecast_status_.ok()) return posecast_status_; \
  } while (0)

#define POSECAST_CONCAT_INNER_(a, b) a##b
#define POSECAST_CONCAT_(a, b) POSECAST_CONCAT_INNER_(a, b)

/// `POSECAST_ASSIGN_OR_RETURN(auto x, Foo());` binds the value or returns the failure.
#define POSECAST_ASSIGN_OR_RETURN(lhs, expr) \
  POSECAST_ASSIGN_OR_RETURN_IMPL_(POSECAST_CONCAT_(posecast_statusor_, __COUNTER__), lhs, expr)
#define POSECAST_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                                    \
  if (!tmp.ok()) return tmp.status();                   \
  lhs = std::move(tmp).value()

/// A precondition: a programmer error when false. Aborts with file and line.
#define POSECAST_CHECK(cond)                                                                    \
  do {                                                                                          \
    if (!(cond)) {                                                                              \
      std::fprintf(stderr, "posecast: check failed at %s:%d: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                             \
    }                                                                                           \
  } while (0)
