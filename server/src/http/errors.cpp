#include "http/errors.h"

#include "probe/document.h"

namespace probe::server {

std::string dumpJson(const nlohmann::json& j) {
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void sendError(httplib::Response& res, int status, const std::string& code,
               const std::string& message) {
    res.status = status;
    res.set_content(dumpJson(errorDocument(code, message)) + "\n", "application/json");
}

int statusOf(ErrorKind kind) {
    switch (kind) {
        case ErrorKind::BadParameter:
            return 400;
        case ErrorKind::TooLarge:
            return 413;
        case ErrorKind::Undecodable:
            return 415;
        case ErrorKind::Unusable:
            return 422;
        case ErrorKind::Internal:
            return 500;
    }
    return 500;
}

int statusOf(ServiceErrorKind kind) {
    switch (kind) {
        case ServiceErrorKind::BadRequest:
            return 400;
        case ServiceErrorKind::NotFound:
            return 404;
        case ServiceErrorKind::Overloaded:
            return 429;
        case ServiceErrorKind::Unavailable:
            return 503;
        case ServiceErrorKind::Deadline:
            return 504;
    }
    return 500;
}

Refusal refusalOf(ReadRefusal refusal) {
    switch (refusal) {
        case ReadRefusal::RequestLineTooLong:
            return {414,
                    "URI Too Long",
                    "uri_too_long",
                    "the request line is longer than 8 KiB",
                    "request_line_too_long",
                    false};
        case ReadRefusal::HeaderTooLarge:
            return {431,
                    "Request Header Fields Too Large",
                    "request_header_fields_too_large",
                    "a header line is longer than 8 KiB, or all of them longer than "
                    "--max-header-kb",
                    "header_too_large",
                    false};
        case ReadRefusal::Timeout:
            return {408,
                    "Request Timeout",
                    "request_timeout",
                    "the request did not arrive in time (--header-timeout-s for the headers, "
                    "--min-upload-rate-kb for the body, --read-timeout between two reads)",
                    "timeout",
                    false};
        case ReadRefusal::BodyTooLarge:
            return {413,
                    "Payload Too Large",
                    "payload_too_large",
                    "the request body is larger than the server accepts (--max-upload-mb)",
                    "body_too_large",
                    false};
        case ReadRefusal::Malformed:
            return {400,
                    "Bad Request",
                    "bad_request",
                    "malformed request: its request line, a header field or its framing "
                    "(Content-Length, Transfer-Encoding, chunks) breaks HTTP/1.1 (RFC 9112)",
                    "malformed",
                    false};
        case ReadRefusal::UnsupportedCoding:
            return {501,
                    "Not Implemented",
                    "not_implemented",
                    "the only transfer coding this server reads is chunked",
                    "unsupported_coding",
                    false};
        case ReadRefusal::VersionNotSupported:
            return {505,
                    "HTTP Version Not Supported",
                    "http_version_not_supported",
                    "this server speaks HTTP/1.0 and HTTP/1.1",
                    "http_version",
                    false};
        case ReadRefusal::BodyBudget:
            return {503,
                    "Service Unavailable",
                    "busy",
                    "the server is receiving as many request bodies as it holds in memory "
                    "(--body-budget-mb); try again",
                    "body_budget",
                    true};
        case ReadRefusal::TooManyConnections:
            return {503,
                    "Service Unavailable",
                    "too_many_connections",
                    "the server holds as many connections as it allows (--max-connections)",
                    "max_connections",
                    true};
        case ReadRefusal::TooManyFromAddress:
            return {503,
                    "Service Unavailable",
                    "too_many_connections",
                    "this client address holds as many connections as it may "
                    "(--max-connections-per-ip)",
                    "max_connections_per_ip",
                    true};
        case ReadRefusal::ShuttingDown:
            return {503,
                    "Service Unavailable",
                    "shutting_down",
                    "the server is stopping; send the request again (to another replica)",
                    "shutting_down",
                    true};
        case ReadRefusal::None:
            break;
    }
    return {400, "Bad Request", "bad_request", "malformed request", "malformed", false};
}

std::string refusalResponse(const Refusal& r) {
    const std::string body = dumpJson(errorDocument(r.code, r.message)) + "\n";
    return "HTTP/1.1 " + std::to_string(r.status) + " " + r.reason +
           "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
           (r.retryAfter ? "\r\nRetry-After: 1" : "") + "\r\nConnection: close\r\n\r\n" + body;
}

}  // namespace probe::server
