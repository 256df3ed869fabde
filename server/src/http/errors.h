// The contract's error answers: `{"error": {"code", "message"}}` with the status of each kind
// of failure (the core's probe::Error, the service's ServiceError, a refused read), and the
// one place where a handler's exceptions become such an answer.
#pragma once

#include <httplib.h>

#include <nlohmann/json.hpp>
#include <string>

#include "probe/error.h"
#include "service/service.h"
#include "transport/request_limits.h"

namespace probe::server {

// The code of every 500 (the core and the document libraries raise it with ErrorKind::Internal).
inline constexpr const char* kInternalCode = "internal";

// JSON text that never throws on bytes that are not UTF-8 (messages may quote user input).
std::string dumpJson(const nlohmann::json& j);

void sendError(httplib::Response& res, int status, const std::string& code,
               const std::string& message);

int statusOf(ErrorKind kind);
int statusOf(ServiceErrorKind kind);

// Runs a handler body, turning every failure into the contract's JSON error.
template <class F>
void guarded(httplib::Response& res, F&& body) {
    try {
        body();
    } catch (const Error& e) {
        sendError(res, statusOf(e.kind()), e.code(), e.what());
    } catch (const ServiceError& e) {
        if (e.kind() == ServiceErrorKind::Overloaded) res.set_header("Retry-After", "1");
        sendError(res, statusOf(e.kind()), e.code(), e.what());
    } catch (const std::exception& e) {
        sendError(res, 500, kInternalCode, e.what());
    }
}

// The answer to a request that the transport refused while receiving it.
struct Refusal {
    int status;
    const char* reason;  // the status line's phrase
    const char* code;
    const char* message;
    const char* label;  // probe_http_refused_total{reason=...}
    bool retryAfter;    // 503: the client may try again in a second
};
Refusal refusalOf(ReadRefusal refusal);

// A whole HTTP/1.1 response for `r` (JSON error body, Connection: close).
std::string refusalResponse(const Refusal& r);

}  // namespace probe::server
