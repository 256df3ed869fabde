// Raw HTTP/1.1 over a socket for the transport tests: what the server sends until it closes
// (and whether it closed, reset, or just went quiet), and that byte stream split into its
// responses.
#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace probe::test {

struct RawReply {
    std::string bytes;      // everything received
    bool closed = false;    // an orderly end (FIN) came
    bool reset = false;     // the connection was reset (ECONNRESET)
    double seconds = 0.0;   // from the call to the end (or to the limit)
};
// Reads `fd` until the server closes it or `limit` passes.
RawReply readUntilClosed(int fd, std::chrono::milliseconds limit);

struct RawResponse {
    int status = 0;
    std::string head;           // status line and header lines
    bool connectionClose = false;  // Connection: close
    std::string body;
};
// The whole responses in `bytes` (a body by Content-Length); a cut-off tail is left out.
std::vector<RawResponse> splitResponses(const std::string& bytes);

}  // namespace probe::test
