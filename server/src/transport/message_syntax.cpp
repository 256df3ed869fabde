#include "transport/message_syntax.h"

#include <algorithm>
#include <cstring>

namespace probe::server {
namespace {

// tchar (RFC 9110 5.6.2): the characters of a token.
bool isTokenChar(char c) {
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) return true;
    return c != '\0' && std::strchr("!#$%&'*+-.^_`|~", c) != nullptr;
}

bool isToken(std::string_view s) {
    if (s.empty()) return false;
    for (char c : s)
        if (!isTokenChar(c)) return false;
    return true;
}

// A field value's octets: visible ASCII, obs-text, SP and HTAB; never CR, LF, NUL or another
// control (RFC 9110 5.5).
bool isFieldValueChar(char c) {
    const auto u = static_cast<unsigned char>(c);
    return u == '\t' || (u >= 0x20 && u != 0x7f);
}

// A request-target's octets: visible ASCII (no whitespace, no control, no obs-text).
bool isTargetChar(char c) {
    const auto u = static_cast<unsigned char>(c);
    return u > 0x20 && u < 0x7f;
}

bool isDigit(char c) { return c >= '0' && c <= '9'; }

std::string_view trimWhitespace(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
}

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        char x = a[i], y = b[i];
        if (x >= 'A' && x <= 'Z') x = char(x - 'A' + 'a');
        if (y >= 'A' && y <= 'Z') y = char(y - 'A' + 'a');
        if (x != y) return false;
    }
    return true;
}

}  // namespace

RequestLine parseRequestLine(std::string_view line) {
    RequestLine out;
    out.refusal = ReadRefusal::Malformed;
    const std::size_t sp1 = line.find(' ');
    if (sp1 == std::string_view::npos || !isToken(line.substr(0, sp1))) return out;
    const std::size_t sp2 = line.find(' ', sp1 + 1);
    if (sp2 == std::string_view::npos) return out;  // "GET /": no version (HTTP/0.9)
    const std::string_view target = line.substr(sp1 + 1, sp2 - sp1 - 1);
    if (target.empty()) return out;
    for (char c : target)
        if (!isTargetChar(c)) return out;
    // HTTP-version = "HTTP/" DIGIT "." DIGIT, case-sensitive; nothing after it.
    const std::string_view version = line.substr(sp2 + 1);
    if (version.size() != 8 || version.substr(0, 5) != "HTTP/" || !isDigit(version[5]) ||
        version[6] != '.' || !isDigit(version[7]))
        return out;
    if (version[5] != '1') {
        out.refusal = ReadRefusal::VersionNotSupported;
        return out;
    }
    out.refusal = ReadRefusal::None;
    out.minorVersion = version[7] - '0';
    return out;
}

bool parseFieldLine(std::string_view line, std::string_view& name, std::string_view& value) {
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos) return false;
    // The name is a token up to the colon: no whitespace before it, and none leading the line
    // (obs-fold).
    if (!isToken(line.substr(0, colon))) return false;
    const std::string_view raw = line.substr(colon + 1);
    for (char c : raw)
        if (!isFieldValueChar(c)) return false;
    name = line.substr(0, colon);
    value = trimWhitespace(raw);
    return true;
}

bool validHost(std::string_view value) {
    for (char c : value) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || isDigit(c) ||
                        (c != '\0' && std::strchr("-._~!$&'()*+,;=:%[]", c) != nullptr);
        if (!ok) return false;
    }
    return true;
}

void TransferCodings::add(std::string_view value) {
    present_ = true;
    std::size_t pos = 0;
    while (pos <= value.size()) {
        const std::size_t comma = std::min(value.find(',', pos), value.size());
        const std::string_view coding = trimWhitespace(value.substr(pos, comma - pos));
        pos = comma + 1;
        if (coding.empty()) continue;  // empty list elements are ignored (RFC 9110 5.6.1)
        if (lastChunked_) chunkedBefore_ = true;  // something follows chunked
        lastChunked_ = equalsIgnoreCase(coding, "chunked");
        if (!lastChunked_) other_ = true;
        empty_ = false;
    }
}

ReadRefusal TransferCodings::verdict() const {
    if (!present_) return ReadRefusal::None;
    if (empty_ || !lastChunked_ || chunkedBefore_) return ReadRefusal::Malformed;
    if (other_) return ReadRefusal::UnsupportedCoding;
    return ReadRefusal::None;
}

}  // namespace probe::server
