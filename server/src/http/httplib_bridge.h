// The one place that reaches into httplib beyond its public API. httplib 0.11's
// Server::process_request (protected) reads one request from any httplib::Stream, routes it
// and writes the response to the same stream; we give it a stream over a request the
// transport has already received whole, writing into a ResponseSink. What this relies on:
// - process_request(Stream&, bool close_connection, bool& connection_closed, setup) reads the
//   request line, the headers and (for handlers without a ContentReader) the body from the
//   stream, and returns whether a response was written;
// - setup_request runs after the headers are parsed and before `Expect: 100-continue` is
//   answered, so that removing that header there stops a second "100 Continue" (the
//   transport sent one when the body was still to come).
// Checked against the version below; another httplib must be read again before this builds.
#pragma once

#include <httplib.h>

#include <string_view>

#include "transport/received_request.h"

static_assert(std::string_view(CPPHTTPLIB_VERSION) == "0.11.4",
              "httplib_bridge relies on httplib 0.11.4's protected Server::process_request");

namespace probe::server {

class HttplibBridge : public httplib::Server {
  public:
    // A response written while the server drains says Connection: close (set after routing,
    // so that a request received before the drain and answered during it says so too).
    HttplibBridge();
    // Parses, routes and answers `request` into `sink` on the calling thread; true when the
    // connection may carry another request.
    bool serve(const ReceivedRequest& request, ResponseSink& sink);
};

// The request the calling thread is serving (null outside serve()): handlers that take a body
// as it was received read it here instead of through a copy.
const ReceivedRequest* currentRequest();

}  // namespace probe::server
