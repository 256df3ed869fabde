#include "http/replies.h"

namespace probe::server {

bool etagMatches(const std::string& header, const std::string& etag) {
    std::size_t pos = 0;
    while (pos < header.size()) {
        std::size_t end = header.find(',', pos);
        if (end == std::string::npos) end = header.size();
        std::string tag = header.substr(pos, end - pos);
        tag.erase(0, tag.find_first_not_of(" \t"));
        tag.erase(tag.find_last_not_of(" \t") + 1);
        if (tag.rfind("W/", 0) == 0) tag.erase(0, 2);
        if (tag == "*" || tag == etag) return true;
        pos = end + 1;
    }
    return false;
}

void sendReply(const httplib::Request& req, httplib::Response& res, const ProbeReply& reply,
               int status) {
    res.set_header("ETag", reply.etag);
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Probe-Id", reply.id);
    res.set_header("X-Probe-Cache", std::string(sourceName(reply.source)));
    if ((req.method == "GET" || req.method == "HEAD") && req.has_header("If-None-Match") &&
        etagMatches(req.get_header_value("If-None-Match"), reply.etag)) {
        res.status = 304;
        return;
    }
    res.status = status;
    res.set_content(*reply.body, reply.contentType);
}

}  // namespace probe::server
