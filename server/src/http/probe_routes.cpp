// The probe routes of the table: POST /v1/probes, GET /v1/probes/{id} and its preview.png.
#include <string_view>
#include <vector>

#include "http/app.h"
#include "http/bearer_auth.h"
#include "http/errors.h"
#include "http/replies.h"
#include "probe/document.h"

namespace probe::server {
namespace {

KeyValues queryOf(const httplib::Request& req) {
    KeyValues kv;
    for (const auto& [k, v] : req.params) kv.emplace_back(k, v);
    return kv;
}

// Equal strings, in a time that does not depend on where they differ (both are hashed first,
// so neither the length nor a prefix of the secret leaks through timing).
bool constantTimeEquals(std::string_view a, std::string_view b) {
    const std::string ha = sha256Hex(a), hb = sha256Hex(b);
    unsigned diff = 0;
    for (std::size_t i = 0; i < ha.size(); ++i)
        diff |= static_cast<unsigned>(static_cast<unsigned char>(ha[i]) ^
                                      static_cast<unsigned char>(hb[i]));
    return diff == 0;
}

// The multipart fields of an upload as httplib parses them out of the received body.
std::vector<httplib::MultipartFormData> readMultipart(const httplib::ContentReader& read) {
    std::vector<httplib::MultipartFormData> fields;
    const bool ok = read(
        [&](const httplib::MultipartFormData& field) {
            fields.push_back(field);
            return true;
        },
        [&](const char* data, std::size_t size) {
            if (fields.empty()) return false;
            fields.back().content.append(data, size);
            return true;
        });
    if (!ok)
        throw ServiceError(ServiceErrorKind::BadRequest, "bad_request",
                           "the multipart/form-data body cannot be parsed");
    return fields;
}

const httplib::MultipartFormData* field(const std::vector<httplib::MultipartFormData>& fields,
                                        std::string_view name) {
    for (const auto& f : fields)
        if (f.name == name) return &f;
    return nullptr;
}

}  // namespace

bool App::authorized(const httplib::Request& req, httplib::Response& res) const {
    if (options_.apiToken.empty()) return true;
    const std::string auth = req.get_header_value("Authorization");
    const std::optional<std::string_view> token = bearerCredentials(auth);
    const bool ok = token && constantTimeEquals(*token, options_.apiToken);
    if (ok) return true;
    res.set_header("WWW-Authenticate", "Bearer");
    sendError(res, 401, "unauthorized",
              "uploads need the header 'Authorization: Bearer <token>' with this server's "
              "--api-token");
    return false;
}

void App::upload(const httplib::Request& req, httplib::Response& res,
                 const httplib::ContentReader& read) {
    guarded(res, [&] {
        if (!authorized(req, res)) return;
        std::vector<std::string_view> parts;
        std::vector<httplib::MultipartFormData> fields;
        std::string dechunked;
        KnownId known;  // multipart: the id is of the fields, not of the body
        if (req.is_multipart_form_data()) {
            static const char* kFaces[] = {"px", "nx", "py", "ny", "pz", "nz"};
            fields = readMultipart(read);
            if (const auto* probe = field(fields, "probe")) {
                parts.push_back(probe->content);
            } else {
                std::string missing;
                for (const char* face : kFaces) {
                    if (const auto* f = field(fields, face))
                        parts.push_back(f->content);
                    else
                        missing += std::string(missing.empty() ? "" : " ") + face;
                }
                if (!missing.empty())
                    throw ServiceError(
                        ServiceErrorKind::BadRequest, "missing_field",
                        "multipart uploads carry a field 'probe', or six fields px nx py ny pz "
                        "nz; missing: " +
                            missing);
            }
        } else {
            const std::string type = req.get_header_value("Content-Type");
            const std::string base = type.substr(0, type.find(';'));
            if (!base.empty() && base != "application/octet-stream" && base.rfind("image/", 0) != 0)
                throw Error(ErrorKind::Undecodable, "unsupported_media_type",
                            "send the image as application/octet-stream, an image/* type, or "
                            "multipart/form-data; got " +
                                base);
            // A body with a Content-Length is used where the transport received it (one
            // buffer, no copy); a chunked one is undone by httplib first.
            const ReceivedRequest* received = currentRequest();
            if (received && !received->chunked) {
                parts.push_back(received->body());
            } else {
                read([&](const char* data, std::size_t size) {
                    dechunked.append(data, size);
                    return true;
                });
                parts.push_back(dechunked);
            }
            // The image is the whole body: its id is the SHA-256 the transport took.
            if (received) known = {received->bodySha256, received->bodyHashMs};
        }
        ProbeReply reply = service_.upload(parts, queryOf(req), known);
        // 201 + Location only for a probe this upload stored durably. One the store refused
        // is still answered (200, the document), said in `stored` and this header.
        res.set_header("X-Probe-Stored", reply.stored ? "true" : "false");
        if (reply.created) res.set_header("Location", "/v1/probes/" + reply.id);
        sendReply(req, res, reply, reply.created ? 201 : 200);
    });
}

void App::getProbe(const httplib::Request& req, httplib::Response& res) {
    guarded(res,
            [&] { sendReply(req, res, service_.get(req.matches[1].str(), queryOf(req)), 200); });
}

void App::preview(const httplib::Request& req, httplib::Response& res) {
    guarded(res, [&] {
        sendReply(req, res, service_.preview(req.matches[1].str(), queryOf(req)), 200);
    });
}

}  // namespace probe::server
