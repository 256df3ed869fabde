// The syntax of an HTTP/1.1 request's head as RFC 9112 has a server check it, strictly, so that
// no proxy in front of us can read a request's bounds differently than we do (request
// smuggling): the request line (section 3), field lines (5.1, 5.2, and 2.2's bare CR), the
// Host field (3.2) and Transfer-Encoding (6.1). Pure functions over one line without its
// line end (a trailing CR already removed), so that they are tested alone.
#pragma once

#include <string_view>

#include "transport/request_limits.h"

namespace probe::server {

// A request line: method SP request-target SP HTTP-version, each separated by exactly one SP.
struct RequestLine {
    ReadRefusal refusal = ReadRefusal::None;  // Malformed (400) or VersionNotSupported (505)
    int minorVersion = 0;                     // HTTP/1.x
};
RequestLine parseRequestLine(std::string_view line);

// A field line: a token, a colon right after it, then a value of visible characters, spaces
// and tabs (no CR, LF, NUL or other control). A line that starts with a space or tab (obs-fold,
// or whitespace before the first field) is not one. On success `name` and `value` (without its
// surrounding whitespace) are set.
bool parseFieldLine(std::string_view line, std::string_view& name, std::string_view& value);

// A Host value: uri-host [":" port], empty allowed (RFC 3986 characters, no whitespace).
bool validHost(std::string_view value);

// What one or more Transfer-Encoding values ask for, all its field lines together.
class TransferCodings {
  public:
    // Adds one field line's value (a comma-separated list of codings).
    void add(std::string_view value);
    bool present() const { return present_; }
    // None: chunked is the final coding and the only one. Malformed: chunked is not the final
    // coding, appears twice, or the list is empty (the body's end cannot be known).
    // UnsupportedCoding: chunked is final but another coding (gzip, ...) is applied too.
    ReadRefusal verdict() const;

  private:
    bool present_ = false;
    bool empty_ = true;          // no coding named yet
    bool lastChunked_ = false;   // the last coding named so far is chunked
    bool chunkedBefore_ = false; // chunked was named before another coding, or twice
    bool other_ = false;         // a coding other than chunked was named
};

}  // namespace probe::server
