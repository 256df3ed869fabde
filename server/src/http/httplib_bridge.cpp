#include "http/httplib_bridge.h"

#include <algorithm>
#include <cstring>

namespace probe::server {
namespace {

thread_local const ReceivedRequest* tlsRequest = nullptr;

// A received request as httplib reads it, the response going to a sink.
class ReceivedStream final : public httplib::Stream {
  public:
    ReceivedStream(const ReceivedRequest& request, ResponseSink& sink)
        : request_(request), rest_(request.bytes), sink_(sink) {}

    bool is_readable() const override { return !rest_.empty(); }
    bool is_writable() const override { return true; }
    ssize_t read(char* ptr, size_t size) override {
        const size_t n = std::min(size, rest_.size());
        std::memcpy(ptr, rest_.data(), n);
        rest_.remove_prefix(n);
        return static_cast<ssize_t>(n);
    }
    ssize_t write(const char* ptr, size_t size) override {
        return sink_.write(ptr, size) ? static_cast<ssize_t>(size) : -1;
    }
    void get_remote_ip_and_port(std::string& ip, int& port) const override {
        ip = std::string(request_.remoteIp);
        port = request_.remotePort;
    }
    void get_local_ip_and_port(std::string& ip, int& port) const override {
        ip.clear();
        port = 0;
    }
    // No descriptor: httplib must not wait on one (nothing here ever blocks).
    socket_t socket() const override { return INVALID_SOCKET; }

  private:
    const ReceivedRequest& request_;
    std::string_view rest_;
    ResponseSink& sink_;
};

}  // namespace

HttplibBridge::HttplibBridge() {
    set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
        const ReceivedRequest* request = currentRequest();
        if (request && request->draining && request->draining->load())
            res.set_header("Connection", "close");
    });
}

bool HttplibBridge::serve(const ReceivedRequest& request, ResponseSink& sink) {
    ReceivedStream stream(request, sink);
    tlsRequest = &request;
    bool closed = false;
    const bool written = process_request(
        stream, request.last, closed, [](httplib::Request& req) { req.headers.erase("Expect"); });
    tlsRequest = nullptr;
    return written && !closed && !(request.draining && request.draining->load());
}

const ReceivedRequest* currentRequest() { return tlsRequest; }

}  // namespace probe::server
