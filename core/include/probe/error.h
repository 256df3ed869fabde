// Errors of the core: one exception type whose kind maps onto the public contract's
// status codes (400, 413, 415, 422) and whose code is a stable slug.
#pragma once

#include <stdexcept>
#include <string>

namespace probe {

enum class ErrorKind {
    BadParameter,  // a parameter value the caller chose is not allowed (HTTP 400, CLI exit 2)
    TooLarge,      // too many bytes or pixels, decided before decoding (HTTP 413)
    Undecodable,   // not an image of a type we read (HTTP 415)
    Unusable,      // of a type we read, but truncated, corrupt or unusable: non-finite pixels,
                   // wrong shape (HTTP 422)
    Internal,      // a bug or an environment failure (HTTP 500)
};

class Error : public std::runtime_error {
public:
    Error(ErrorKind kind, std::string code, const std::string& message)
        : std::runtime_error(message), kind_(kind), code_(std::move(code)) {}
    ErrorKind kind() const { return kind_; }
    // Stable machine-readable slug, e.g. "non_finite_pixels".
    const std::string& code() const { return code_; }

private:
    ErrorKind kind_;
    std::string code_;
};

}  // namespace probe
