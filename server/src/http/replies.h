// How a ProbeReply (a document, an export or a PNG) goes out: its strong ETag, 304 when
// If-None-Match matches it, the probe's id and where the answer came from.
#pragma once

#include <httplib.h>

#include <string>

#include "service/service.h"

namespace probe::server {

// If-None-Match against `etag` (weak comparison, as RFC 9110 asks for this header).
bool etagMatches(const std::string& header, const std::string& etag);

void sendReply(const httplib::Request& req, httplib::Response& res, const ProbeReply& reply,
               int status);

}  // namespace probe::server
