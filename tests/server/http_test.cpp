// probe-server over real HTTP: the REAL binary on a free loopback port, driven by
// httplib::Client. Uploads and ids, stored parameters, multipart and six faces, ETags, every
// error status with its JSON body, coalescing of 16 parallel uploads, restart and corrupted
// cache files, static files without escapes, CORS, and the server healthy after all of it.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "probe/document.h"
#include "server_process.h"

namespace fs = std::filesystem;
using nlohmann::json;
using probe::test::connectTo;
using probe::test::makeHdr;
using probe::test::makeTempDir;
using probe::test::metric;
using probe::test::ServerProcess;
using probe::test::settledRenderer;

namespace {

const fs::path kShared = PROBE_SHARED_DIR;

// A PFM with one NaN texel: decodable but unusable (422).
std::string nanPfm() {
    std::string s = "PF\n8 4\n-1.0\n";
    std::vector<float> v(96, 1.0f);
    v[40] = std::nanf("");
    s.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
    return s;
}

std::string readFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

json body(const httplib::Result& r) { return json::parse(r->body); }

// The error contract: JSON {"error": {"code", "message"}} with both non-empty.
void expectError(const httplib::Result& r, int status, const std::string& code = "") {
    ASSERT_TRUE(r) << "no response";
    EXPECT_EQ(r->status, status) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
    json j;
    ASSERT_NO_THROW(j = json::parse(r->body)) << r->body;
    ASSERT_TRUE(j.contains("error")) << r->body;
    EXPECT_FALSE(j["error"].value("code", "").empty());
    EXPECT_FALSE(j["error"].value("message", "").empty());
    if (!code.empty()) {
        EXPECT_EQ(j["error"]["code"], code) << r->body;
    }
}

httplib::Result post(ServerProcess& s, const std::string& bytes, const std::string& query = "",
                     const std::string& type = "application/octet-stream") {
    return s.client()->Post(("/v1/probes" + query).c_str(), bytes, type.c_str());
}

class Server : public ::testing::Test {
  protected:
    void SetUp() override { dir_ = makeTempDir("probe-server-test"); }
    void TearDown() override {
        // After everything a test did, the server still answers /healthz.
        for (auto* s : servers_) {
            if (!s->started() || s->stopped()) continue;
            EXPECT_TRUE(s->alive()) << s->log();
            auto r = s->client()->Get("/healthz");
            ASSERT_TRUE(r);
            EXPECT_EQ(r->status, 200);
            EXPECT_EQ(body(r)["status"], "ok");
            EXPECT_EQ(s->stop(), 0) << "clean exit on SIGTERM";
        }
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    ServerProcess& start(std::vector<std::string> extra = {}, const std::string& cache = "cache") {
        owned_.push_back(std::make_unique<ServerProcess>(dir_ / cache, std::move(extra)));
        servers_.push_back(owned_.back().get());
        EXPECT_TRUE(owned_.back()->started()) << owned_.back()->log();
        return *owned_.back();
    }
    fs::path dir_;
    std::vector<std::unique_ptr<ServerProcess>> owned_;
    std::vector<ServerProcess*> servers_;
};

}  // namespace

TEST_F(Server, UploadThenReuploadKnowsTheProbe) {
    auto& s = start();
    const std::string hdr = makeHdr(64, 32, 1);
    const std::string id = probe::sha256Hex(hdr);
    auto first = post(s, hdr);
    ASSERT_TRUE(first);
    ASSERT_EQ(first->status, 201) << first->body;
    EXPECT_EQ(first->get_header_value("Location"), "/v1/probes/" + id);
    EXPECT_EQ(first->get_header_value("Access-Control-Allow-Origin"), "*");
    EXPECT_FALSE(first->get_header_value("ETag").empty());
    json doc = body(first);
    EXPECT_EQ(doc["id"], id);
    EXPECT_EQ(doc["layout"], "equirect");
    EXPECT_EQ(doc["width"], 64);
    EXPECT_EQ(doc["order"], 2);
    EXPECT_EQ(doc["frame"], "threejs");
    EXPECT_EQ(doc["coefficients"].size(), 9u);
    EXPECT_EQ(doc["matrices"]["r"].size(), 16u);

    auto again = post(s, hdr);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 200);
    EXPECT_FALSE(again->has_header("Location"));
    EXPECT_EQ(body(again)["id"], id);
    EXPECT_EQ(again->get_header_value("X-Probe-Cache"), "memory");
    EXPECT_EQ(metric(s, "probe_computations_total{outcome=\"ok\"}"), 1.0);
}

// timings_ms names every stage of a request (decode, project, derive, hash, store, json) in
// milliseconds, each a non-negative number, and total is their sum (probe.h's Timings): for
// an upload, for a computation of a stored probe with other parameters, and unchanged in a
// cached answer (which carries its computation's). No figure is compared with a time.
TEST_F(Server, TimingsNameEveryStageAndTotalIsTheirSum) {
    auto& s = start();
    const std::string hdr = makeHdr(64, 32, 7);
    const std::string id = probe::sha256Hex(hdr);
    auto expectStages = [](const json& doc) {
        ASSERT_TRUE(doc.contains("timings_ms")) << doc.dump();
        const json& t = doc["timings_ms"];
        double sum = 0.0;
        for (const char* stage : {"decode", "project", "derive", "hash", "store", "json"}) {
            SCOPED_TRACE(stage);
            ASSERT_TRUE(t.contains(stage) && t[stage].is_number()) << t.dump();
            EXPECT_GE(t[stage].get<double>(), 0.0) << t.dump();
            sum += t[stage].get<double>();
        }
        ASSERT_TRUE(t.contains("total") && t["total"].is_number()) << t.dump();
        const double total = t["total"].get<double>();
        EXPECT_GE(total, sum * (1 - 1e-12)) << t.dump();
        EXPECT_LE(total, sum * (1 + 1e-12)) << t.dump();
        EXPECT_GT(t["decode"].get<double>() + t["project"].get<double>(), 0.0) << t.dump();
    };
    auto first = post(s, hdr);
    ASSERT_TRUE(first);
    ASSERT_EQ(first->status, 201) << first->body;
    const json uploaded = body(first);
    expectStages(uploaded);
    EXPECT_GT(uploaded["timings_ms"]["hash"].get<double>(), 0.0) << "the upload was hashed";

    auto again = post(s, hdr);
    ASSERT_TRUE(again);
    ASSERT_EQ(again->status, 200) << again->body;
    EXPECT_EQ(body(again)["timings_ms"], uploaded["timings_ms"]) << "a cached answer is the same";

    // A chunked upload of the same bytes: the id the transport hashed from the chunks' data.
    const std::string chunkedHdr = makeHdr(64, 32, 8);
    auto chunked = s.client()->Post(
        "/v1/probes",
        [&](size_t offset, httplib::DataSink& sink) {
            const size_t n = std::min<size_t>(1000, chunkedHdr.size() - offset);
            sink.write(chunkedHdr.data() + offset, n);
            if (offset + n == chunkedHdr.size()) sink.done();
            return true;
        },
        "application/octet-stream");
    ASSERT_TRUE(chunked);
    ASSERT_EQ(chunked->status, 201) << chunked->body;
    EXPECT_EQ(body(chunked)["id"], probe::sha256Hex(chunkedHdr));
    expectStages(body(chunked));

    auto other = s.client()->Get(("/v1/probes/" + id + "?order=1").c_str());
    ASSERT_TRUE(other);
    ASSERT_EQ(other->status, 200) << other->body;
    EXPECT_EQ(other->get_header_value("X-Probe-Cache"), "computed");
    expectStages(body(other));
}

TEST_F(Server, StoredProbeKeepsItsParametersAndQueriesOverrideThem) {
    auto& s = start();
    const std::string hdr = makeHdr(64, 32, 2);
    auto up = post(s, hdr, "?order=1&frame=paper");
    ASSERT_TRUE(up);
    ASSERT_EQ(up->status, 201) << up->body;
    const std::string id = body(up)["id"];
    EXPECT_EQ(body(up)["coefficients"].size(), 4u);

    auto c = s.client();
    auto stored = c->Get(("/v1/probes/" + id).c_str());
    ASSERT_TRUE(stored);
    ASSERT_EQ(stored->status, 200);
    EXPECT_EQ(body(stored)["order"], 1);
    EXPECT_EQ(body(stored)["frame"], "paper");

    auto order2 = c->Get(("/v1/probes/" + id + "?order=2").c_str());
    ASSERT_TRUE(order2);
    EXPECT_EQ(body(order2)["order"], 2);
    EXPECT_EQ(body(order2)["frame"], "paper");
    auto three = c->Get(("/v1/probes/" + id + "?frame=threejs&order=2").c_str());
    ASSERT_TRUE(three);
    json p = body(order2), t = body(three);
    EXPECT_EQ(t["frame"], "threejs");
    // paper = threejs with x negated: L11 (k = 3) flips sign, L10 (k = 2) does not.
    EXPECT_NEAR(double(p["coefficients"][3][0]), -double(t["coefficients"][3][0]), 1e-9);
    EXPECT_NEAR(double(p["coefficients"][2][0]), double(t["coefficients"][2][0]), 1e-9);

    auto glsl = c->Get(("/v1/probes/" + id + "?format=glsl").c_str());
    ASSERT_TRUE(glsl);
    EXPECT_EQ(glsl->status, 200);
    EXPECT_NE(glsl->get_header_value("Content-Type").find("text/plain"), std::string::npos);
    EXPECT_NE(glsl->body.find("probeIrradiance"), std::string::npos);
    auto three_js = c->Get(("/v1/probes/" + id + "?format=threejs").c_str());
    ASSERT_TRUE(three_js);
    EXPECT_EQ(three_js->status, 200);
    EXPECT_NO_THROW(json::parse(three_js->body));
    // Formats of one parameter set come from one computation.
    EXPECT_EQ(metric(s, "probe_computations_total{outcome=\"ok\"}"), 3.0);
}

// precision=double is computed apart from the default and cached apart from it (the cache key
// holds it): each answer says its precision, and the float and double coefficients differ by
// float rounding (~1e-7 of the largest), never by more. A bad word is 400 bad_parameter naming
// the allowed ones; an upload with precision=double keeps it as the stored probe's parameter.
TEST_F(Server, PrecisionDoubleIsComputedAndCachedApart) {
    auto& s = start();
    auto c = s.client();
    const std::string hdr = makeHdr(64, 32, 30);
    auto up = post(s, hdr, "?frame=paper");
    ASSERT_TRUE(up);
    ASSERT_EQ(up->status, 201) << up->body;
    const json single = body(up);
    const std::string id = single["id"];
    EXPECT_FALSE(single.contains("precision")) << "the default document is unchanged";

    auto dbl = c->Get(("/v1/probes/" + id + "?precision=double").c_str());
    ASSERT_TRUE(dbl);
    ASSERT_EQ(dbl->status, 200) << dbl->body;
    EXPECT_EQ(dbl->get_header_value("X-Probe-Cache"), "computed");
    const json precise = body(dbl);
    EXPECT_EQ(precise["precision"], "double");
    double largest = 0.0, diff = 0.0;
    for (std::size_t k = 0; k < 9; ++k)
        for (int ch = 0; ch < 3; ++ch) {
            const double f = single["coefficients"][k][ch], d = precise["coefficients"][k][ch];
            largest = std::max(largest, std::abs(d));
            diff = std::max(diff, std::abs(f - d));
        }
    EXPECT_GT(diff, 0.0) << "double lanes round differently from float lanes";
    EXPECT_LT(diff, 1e-6 * largest);

    // Each from its own cache entry: the same bodies again, neither served for the other.
    auto floatAgain = c->Get(("/v1/probes/" + id + "?precision=float").c_str());
    ASSERT_TRUE(floatAgain);
    EXPECT_EQ(floatAgain->get_header_value("X-Probe-Cache"), "memory");
    EXPECT_EQ(body(floatAgain)["coefficients"], single["coefficients"]);
    EXPECT_FALSE(body(floatAgain).contains("precision"));
    auto doubleAgain = c->Get(("/v1/probes/" + id + "?precision=double").c_str());
    ASSERT_TRUE(doubleAgain);
    EXPECT_EQ(doubleAgain->get_header_value("X-Probe-Cache"), "memory");
    EXPECT_EQ(doubleAgain->body, dbl->body);
    EXPECT_EQ(metric(s, "probe_computations_total{outcome=\"ok\"}"), 2.0);

    auto bad = c->Get(("/v1/probes/" + id + "?precision=quad").c_str());
    expectError(bad, 400, "bad_parameter");
    EXPECT_NE(body(bad)["error"]["message"].get<std::string>().find(
                  "parameter precision=quad is not allowed; use float|double"),
              std::string::npos)
        << bad->body;
    expectError(post(s, makeHdr(64, 32, 31), "?precision=Double"), 400, "bad_parameter");

    // Uploaded with precision=double: the stored probe answers in double until told otherwise.
    auto upDouble = post(s, makeHdr(64, 32, 32), "?precision=double");
    ASSERT_TRUE(upDouble);
    ASSERT_EQ(upDouble->status, 201) << upDouble->body;
    const std::string other = body(upDouble)["id"];
    EXPECT_EQ(body(upDouble)["precision"], "double");
    EXPECT_EQ(body(c->Get(("/v1/probes/" + other).c_str()))["precision"], "double");
    EXPECT_FALSE(body(c->Get(("/v1/probes/" + other + "?precision=float").c_str()))
                     .contains("precision"));
}

// The removed tolerance: any value but 0 is 400 bad_parameter saying it was removed, on an
// upload and on a stored probe; tolerance=0 is the default answer from the same cache entry.
TEST_F(Server, RemovedToleranceIsRefusedSayingSo) {
    auto& s = start();
    auto c = s.client();
    const std::string hdr = makeHdr(64, 32, 33);
    auto refused = post(s, hdr, "?tolerance=1e-3");
    expectError(refused, 400, "bad_parameter");
    EXPECT_NE(body(refused)["error"]["message"].get<std::string>().find(
                  "parameter tolerance=1e-3 is not taken: tolerance was removed"),
              std::string::npos)
        << refused->body;
    auto up = post(s, hdr);
    ASSERT_TRUE(up);
    ASSERT_EQ(up->status, 201) << "the refused upload stored nothing: " << up->body;
    const std::string id = body(up)["id"];
    expectError(c->Get(("/v1/probes/" + id + "?tolerance=0.5").c_str()), 400, "bad_parameter");
    auto zero = c->Get(("/v1/probes/" + id + "?tolerance=0").c_str());
    ASSERT_TRUE(zero);
    EXPECT_EQ(zero->status, 200);
    EXPECT_EQ(zero->get_header_value("X-Probe-Cache"), "memory");
    EXPECT_EQ(body(zero)["coefficients"], body(up)["coefficients"]);
}

TEST_F(Server, MultipartProbeFieldAndSixFaces) {
    auto& s = start();
    const std::string hdr = makeHdr(64, 32, 3);
    httplib::MultipartFormDataItems one = {{"probe", hdr, "probe.hdr", "image/vnd.radiance"}};
    auto r = s.client()->Post("/v1/probes", one);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201) << r->body;
    EXPECT_EQ(body(r)["id"], probe::sha256Hex(hdr));  // of the file, not of the envelope

    std::vector<std::string> faces;
    std::string all;
    httplib::MultipartFormDataItems six;
    const char* names[] = {"px", "nx", "py", "ny", "pz", "nz"};
    for (int i = 0; i < 6; ++i) {
        faces.push_back(makeHdr(16, 16, 10 + i));
        all += faces.back();
        six.push_back(
            {names[i], faces.back(), std::string(names[i]) + ".hdr", "image/vnd.radiance"});
    }
    auto f = s.client()->Post("/v1/probes?order=1", six);
    ASSERT_TRUE(f);
    ASSERT_EQ(f->status, 201) << f->body;
    json doc = body(f);
    EXPECT_EQ(doc["id"], probe::sha256Hex(all));
    EXPECT_EQ(doc["layout"], "faces");
    EXPECT_EQ(doc["width"], 16);
    auto again = s.client()->Get(("/v1/probes/" + std::string(doc["id"]) + "?order=2").c_str());
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 200);
    EXPECT_EQ(body(again)["layout"], "faces");
    EXPECT_EQ(body(again)["order"], 2);

    six.pop_back();
    expectError(s.client()->Post("/v1/probes", six), 400, "missing_field");
}

TEST_F(Server, SixFacesOfGraceCube) {
    const fs::path cube = kShared / "probes" / "debevec" / "grace_cube";
    if (!fs::is_directory(cube)) GTEST_SKIP() << "no " << cube << " (../shared is absent)";
    auto& s = start();
    std::map<std::string, fs::path> found;
    for (const auto& e : fs::directory_iterator(cube)) {
        std::string stem = e.path().stem().string();
        for (const char* n : {"px", "nx", "py", "ny", "pz", "nz"})
            if (stem == n || (stem.size() > 2 && stem.substr(stem.size() - 2) == n &&
                              !std::isalpha(static_cast<unsigned char>(stem[stem.size() - 3]))))
                found[n] = e.path();
    }
    if (found.size() != 6) GTEST_SKIP() << "grace_cube does not hold px nx py ny pz nz files";
    httplib::MultipartFormDataItems six;
    std::string all;
    for (const char* n : {"px", "nx", "py", "ny", "pz", "nz"}) {
        std::string bytes = readFile(found[n]);
        all += bytes;
        six.push_back({n, bytes, found[n].filename().string(), "application/octet-stream"});
    }
    auto r = s.client()->Post("/v1/probes", six);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 201) << r->body;
    EXPECT_EQ(body(r)["id"], probe::sha256Hex(all));
    EXPECT_EQ(body(r)["layout"], "faces");
}

TEST_F(Server, EtagAndNotModified) {
    auto& s = start();
    const std::string hdr = makeHdr(64, 32, 4);
    auto up = post(s, hdr);
    ASSERT_TRUE(up);
    const std::string id = body(up)["id"], path = "/v1/probes/" + id;
    auto c = s.client();
    auto a = c->Get(path.c_str());
    ASSERT_TRUE(a);
    const std::string etag = a->get_header_value("ETag");
    ASSERT_EQ(etag.size(), 66u);  // "<64 hex>"
    EXPECT_EQ(etag.front(), '"');
    EXPECT_EQ(etag, up->get_header_value("ETag"));  // same bytes, same tag
    auto b = c->Get(path.c_str());
    EXPECT_EQ(b->get_header_value("ETag"), etag);
    EXPECT_EQ(b->body, a->body);

    auto notModified = c->Get(path.c_str(), {{"If-None-Match", etag}});
    ASSERT_TRUE(notModified);
    EXPECT_EQ(notModified->status, 304);
    EXPECT_TRUE(notModified->body.empty());
    EXPECT_EQ(c->Get(path.c_str(), {{"If-None-Match", "\"other\", " + etag}})->status, 304);
    EXPECT_EQ(c->Get(path.c_str(), {{"If-None-Match", "\"other\""}})->status, 200);
    // Another parameter set is another entity.
    auto paper = c->Get((path + "?frame=paper").c_str(), {{"If-None-Match", etag}});
    EXPECT_EQ(paper->status, 200);
    EXPECT_NE(paper->get_header_value("ETag"), etag);
}

TEST_F(Server, EveryErrorHasItsStatusAndJsonBody) {
    auto& s = start({"--max-upload-mb", "1"});
    auto c = s.client();
    std::string random(100000, '\0');
    for (std::size_t i = 0; i < random.size(); ++i) random[i] = char((i * 2654435761u) >> 13);
    expectError(post(s, random), 415);
    expectError(post(s, makeHdr(64, 32, 5), "", "text/plain"), 415, "unsupported_media_type");
    // A decompression bomb: the header claims 8e10 pixels; refused before decoding.
    std::string bomb = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 200000 +X 400000\n";
    bomb += std::string(4096, '\0');
    expectError(post(s, bomb), 413);
    // A body over --max-upload-mb (1 MiB), raw and multipart.
    const std::string big(3 << 20, 'x');
    expectError(post(s, big), 413);
    httplib::MultipartFormDataItems bigPart = {
        {"probe", big, "big.hdr", "application/octet-stream"}};
    expectError(c->Post("/v1/probes", bigPart), 413);
    expectError(post(s, nanPfm()), 422);
    expectError(post(s, makeHdr(60, 32, 5), "?layout=equirect"), 422);  // wrong shape
    expectError(post(s, makeHdr(64, 32, 5), "?order=9"), 400, "bad_parameter");
    expectError(post(s, makeHdr(64, 32, 5), "?frame=left"), 400, "bad_parameter");
    expectError(post(s, makeHdr(64, 32, 5), "?layout=faces"), 400, "bad_parameter");
    expectError(post(s, ""), 400, "empty_body");
    expectError(c->Get(("/v1/probes/" + std::string(64, 'a')).c_str()), 404, "probe_not_found");
    expectError(c->Get("/v1/probes/NOT-AN-ID"), 400, "invalid_id");
    expectError(c->Get("/v1/nothing"), 404);
    expectError(c->Get("/no-such-file.html"), 404);

    auto del = c->Delete(("/v1/probes/" + std::string(64, 'a')).c_str());
    expectError(del, 405, "method_not_allowed");
    EXPECT_EQ(del->get_header_value("Allow"), "GET, HEAD, OPTIONS");
    auto getList = c->Get("/v1/probes");
    expectError(getList, 405);
    EXPECT_EQ(getList->get_header_value("Allow"), "POST, OPTIONS");
    expectError(c->Post("/healthz", "x", "text/plain"), 405);
    expectError(c->Put("/metrics", "x", "text/plain"), 405);

    // Errors on a stored probe's query, and nothing failed was cached.
    auto ok = post(s, makeHdr(64, 32, 6));
    ASSERT_EQ(ok->status, 201);
    const std::string id = body(ok)["id"];
    expectError(c->Get(("/v1/probes/" + id + "?order=7").c_str()), 400);
    expectError(c->Get(("/v1/probes/" + id + "?format=pdf").c_str()), 400);
    EXPECT_EQ(post(s, nanPfm())->status, 422);  // still refused: the failure was not kept
    expectError(c->Get(("/v1/probes/" + probe::sha256Hex(nanPfm())).c_str()), 404);
    EXPECT_GE(metric(s, "probe_computations_total{outcome=\"unusable\"}"), 2.0);
}

TEST_F(Server, PathTraversalNeverEscapes) {
    const fs::path web = dir_ / "site";
    fs::create_directories(web / "web");
    fs::create_directories(web / "shaders");
    std::ofstream(web / "web" / "index.html") << "<!doctype html><title>probe</title>";
    std::ofstream(web / "shaders" / "sphere.frag") << "#version 300 es\n";
    std::ofstream(dir_ / "secret.txt") << "TOP-SECRET";
    fs::create_symlink(dir_ / "secret.txt", web / "web" / "leak.txt");
    auto& s = start({"--web-root", web.string()});
    auto c = s.client();
    auto index = c->Get("/");
    ASSERT_TRUE(index);
    EXPECT_EQ(index->status, 200);
    EXPECT_EQ(index->get_header_value("Content-Type"), "text/html; charset=utf-8");
    EXPECT_NE(index->body.find("<title>probe</title>"), std::string::npos);
    auto shader = c->Get("/shaders/sphere.frag");
    ASSERT_TRUE(shader);
    EXPECT_EQ(shader->status, 200);
    EXPECT_EQ(c->Get("/", {{"If-None-Match", index->get_header_value("ETag")}})->status, 304);

    for (const char* path :
         {"/../secret.txt", "/..%2fsecret.txt", "/%2e%2e/secret.txt", "/shaders/../../secret.txt",
          "/leak.txt", "/v1/probes/..%2f..%2f..%2fetc%2fpasswd", "/v1/probes/..",
          "/v1/probes/%2e%2e%2f%2e%2e%2fsecret.txt", "/..%5c..%5csecret.txt", "/%00",
          "/v1/probes/"
          "../../../../etc/passwd"}) {
        auto r = c->Get(path);
        ASSERT_TRUE(r) << path;
        EXPECT_TRUE(r->status == 404 || r->status == 400) << path << " -> " << r->status;
        EXPECT_EQ(r->body.find("TOP-SECRET"), std::string::npos) << path;
        EXPECT_EQ(r->body.find("root:"), std::string::npos) << path;
        expectError(r, r->status);
    }
}

TEST_F(Server, CorsPreflightAndHeaders) {
    auto& s = start();
    auto c = s.client();
    auto pre = c->Options("/v1/probes", {{"Origin", "http://example.com"},
                                         {"Access-Control-Request-Method", "POST"}});
    ASSERT_TRUE(pre);
    EXPECT_EQ(pre->status, 204);
    EXPECT_EQ(pre->get_header_value("Access-Control-Allow-Origin"), "*");
    EXPECT_NE(pre->get_header_value("Access-Control-Allow-Methods").find("POST"),
              std::string::npos);
    EXPECT_NE(pre->get_header_value("Access-Control-Allow-Headers").find("Content-Type"),
              std::string::npos);
    auto err = c->Get("/v1/probes/nope");
    EXPECT_EQ(err->get_header_value("Access-Control-Allow-Origin"), "*");
    EXPECT_NE(err->get_header_value("Access-Control-Expose-Headers").find("ETag"),
              std::string::npos);
}

TEST_F(Server, SixteenParallelUploadsComputeOnce) {
    // The delay keeps the computation running while all 16 requests arrive.
    auto& s = start({"--debug-compute-delay-ms", "1500", "--threads", "32"});
    const std::string hdr = makeHdr(128, 64, 7);
    std::vector<int> status(16, 0);
    std::vector<std::string> ids(16);
    std::vector<std::thread> threads;
    for (int i = 0; i < 16; ++i)
        threads.emplace_back([&, i] {
            auto r = post(s, hdr);
            if (!r) {
                ADD_FAILURE() << "request " << i << ": " << httplib::to_string(r.error()) << "\n"
                              << s.log();
                return;
            }
            status[i] = r->status;
            ids[i] = json::parse(r->body).value("id", "");
        });
    for (auto& t : threads) t.join();
    int created = 0;
    for (int i = 0; i < 16; ++i) {
        EXPECT_TRUE(status[i] == 200 || status[i] == 201) << status[i];
        created += status[i] == 201;
        EXPECT_EQ(ids[i], probe::sha256Hex(hdr));
    }
    EXPECT_EQ(created, 1);
    EXPECT_EQ(metric(s, "probe_computations_total{outcome=\"ok\"}"), 1.0);
    EXPECT_GE(metric(s, "probe_coalesced_requests_total"), 1.0);
}

TEST_F(Server, FullQueueAnswers429WithRetryAfter) {
    auto& s = start({"--debug-compute-delay-ms", "2000", "--compute-threads", "1", "--queue", "1"});
    const std::string first = makeHdr(64, 32, 100);
    std::optional<httplib::Result> running;
    // While the admitted upload computes, its image is written ahead (on a thread of its own,
    // so shortly after it is admitted); the refused ones leave nothing behind.
    auto staged = [&](const std::string& image) {
        const std::string name = probe::sha256Hex("bytes/" + probe::sha256Hex(image));
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(dir_ / "cache" / "tmp", ec))
            if (e.path().filename().string().rfind(name, 0) == 0) return true;
        return false;
    };
    std::thread busy([&] { running.emplace(post(s, first)); });
    // Wait until that computation holds the only slot of the queue and its image is staged.
    for (int i = 0; i < 300; ++i) {
        auto h = s.client()->Get("/healthz");
        if (h && body(h)["queue"]["pending"] == 1 && staged(first)) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::vector<std::optional<httplib::Result>> results(3);
    std::vector<std::string> images;
    for (int i = 0; i < 3; ++i) images.push_back(makeHdr(64, 32, 101 + i));
    std::vector<std::thread> threads;
    for (int i = 0; i < 3; ++i)
        threads.emplace_back([&, i] { results[i].emplace(post(s, images[i])); });
    for (auto& t : threads) t.join();
    EXPECT_TRUE(staged(first));
    for (const std::string& image : images) EXPECT_FALSE(staged(image));
    busy.join();
    ASSERT_TRUE(running && *running);
    EXPECT_EQ((*running)->status, 201);
    EXPECT_FALSE(staged(first)) << "stored: no longer a temp file";
    for (auto& slot : results) {
        ASSERT_TRUE(slot && *slot);
        const httplib::Result& r = *slot;
        expectError(r, 429, "overloaded");
        EXPECT_EQ(r->get_header_value("Retry-After"), "1");
    }
    EXPECT_EQ(metric(s, "probe_rejected_total"), 3.0);
    // Nothing refused was stored; with the queue free again the same upload succeeds.
    EXPECT_EQ(s.client()->Get(("/v1/probes/" + probe::sha256Hex(images[0])).c_str())->status, 404);
}

// A silent connection holds no worker thread: neither keep-alive connections between requests
// (a proxy's idle pool, a browser's spare sockets) nor connections that never send anything.
// With 2 workers and 8 of them open, a new client is answered at once, and each kept-alive
// connection still carries its next request.
TEST_F(Server, SilentConnectionsHoldNoWorker) {
    auto& s = start({"--threads", "2"});
    const std::string get = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
    auto answer = [](int fd) {
        timeval tv{10, 0};
        ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
        std::string text;
        char buf[4096];
        while (text.find("\r\n\r\n") == std::string::npos ||
               text.find("}\n") == std::string::npos) {
            const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
            if (n <= 0) break;
            text.append(buf, std::size_t(n));
        }
        return text;
    };
    std::vector<int> kept, mute;
    for (int i = 0; i < 4; ++i) {
        kept.push_back(connectTo(s.port()));
        ASSERT_GE(kept.back(), 0);
        ASSERT_EQ(::send(kept.back(), get.data(), get.size(), MSG_NOSIGNAL), ssize_t(get.size()));
        EXPECT_EQ(answer(kept.back()).rfind("HTTP/1.1 200", 0), 0u);
        mute.push_back(connectTo(s.port()));  // connects, sends nothing
        ASSERT_GE(mute.back(), 0);
    }
    const auto start = std::chrono::steady_clock::now();
    auto r = s.client()->Get("/healthz");
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_LT(took, 0.5);  // a worker held by a silent connection would make this wait 5 s
    for (int fd : kept) {  // parked, not closed: the next request on each is answered
        ASSERT_EQ(::send(fd, get.data(), get.size(), MSG_NOSIGNAL), ssize_t(get.size()));
        EXPECT_EQ(answer(fd).rfind("HTTP/1.1 200", 0), 0u);
        ::close(fd);
    }
    for (int fd : mute) ::close(fd);
}

// Requests sent back to back in one write (pipelined) are all answered, in order, also while
// other connections queue for the only worker (the connection then goes behind them with its
// next request already read: it must not wait for the socket to become readable again).
TEST_F(Server, PipelinedRequestsAreAllAnsweredWhileOthersQueue) {
    auto& s = start({"--threads", "1"});
    std::string three;
    for (const char* path : {"/healthz", "/metrics", "/healthz"})
        three += std::string("GET ") + path + " HTTP/1.1\r\nHost: x\r\n\r\n";
    std::atomic<bool> stop{false};
    std::thread others([&] {  // keeps connections queued for the worker
        while (!stop) s.client()->Get("/healthz");
    });
    std::string failure;  // no ASSERT while `others` runs: it must be joined
    for (int round = 0; round < 20 && failure.empty(); ++round) {
        int fd = connectTo(s.port());
        if (fd < 0 ||
            ::send(fd, three.data(), three.size(), MSG_NOSIGNAL) != ssize_t(three.size())) {
            failure = "cannot send";
            break;
        }
        timeval tv{3, 0};  // well under the 5 s after which a forgotten connection is closed
        ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
        std::string text;
        char buf[8192];
        auto count = [&] {
            std::size_t n = 0;
            for (std::size_t at = 0; (at = text.find("HTTP/1.1 200", at)) != std::string::npos;
                 ++at)
                ++n;
            return n;
        };
        while (count() < 3) {
            const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
            if (n <= 0) break;
            text.append(buf, std::size_t(n));
        }
        ::close(fd);
        if (count() != 3)
            failure = "round " + std::to_string(round) + ": " + std::to_string(count()) +
                      " answers: " + text.substr(0, 300);
        else if (text.find("probe_http_requests_total") > text.rfind("HTTP/1.1 200"))
            failure = "answers out of order";
    }
    stop = true;
    others.join();
    EXPECT_EQ(failure, "");
}

TEST_F(Server, RestartKeepsResultsAndCorruptFilesAreRecomputed) {
    const std::string hdr = makeHdr(64, 32, 8);
    const std::string id = probe::sha256Hex(hdr);
    json threejs, paper;
    {
        auto& s = start();
        auto up = post(s, hdr);
        ASSERT_EQ(up->status, 201);
        threejs = body(up);
        auto p = s.client()->Get(("/v1/probes/" + id + "?frame=paper").c_str());
        ASSERT_EQ(p->status, 200);
        paper = body(p);
        EXPECT_EQ(s.stop(), 0);
    }
    // Restart over the same folder: both results come from disk, nothing is computed.
    {
        auto& s = start();
        auto a = s.client()->Get(("/v1/probes/" + id).c_str());
        ASSERT_TRUE(a);
        ASSERT_EQ(a->status, 200) << a->body;
        EXPECT_EQ(a->get_header_value("X-Probe-Cache"), "disk");
        EXPECT_EQ(body(a)["coefficients"], threejs["coefficients"]);
        auto again = post(s, hdr);
        EXPECT_EQ(again->status, 200);  // still known after the restart
        EXPECT_EQ(metric(s, "probe_computations_total{outcome=\"ok\"}"), 0.0);
        EXPECT_EQ(s.stop(), 0);
    }
    // Damage the two result files: flip a byte in one, truncate the other.
    std::vector<fs::path> results;
    for (const auto& e : fs::recursive_directory_iterator(dir_ / "cache" / "objects")) {
        if (!e.is_regular_file()) continue;
        std::string data = readFile(e.path());
        // A result's key: result/<version>/<id>?<parameters>.
        if (data.find("\nresult/") != std::string::npos && data.find("/" + id + "?") != std::string::npos)
            results.push_back(e.path());
    }
    ASSERT_EQ(results.size(), 2u);
    {
        std::string data = readFile(results[0]);
        data[data.size() / 2] ^= 0x04;
        std::ofstream(results[0], std::ios::binary | std::ios::trunc) << data;
        fs::resize_file(results[1], fs::file_size(results[1]) / 2);
    }
    {
        auto& s = start();
        auto c = s.client();
        auto a = c->Get(("/v1/probes/" + id).c_str());
        auto p = c->Get(("/v1/probes/" + id + "?frame=paper").c_str());
        ASSERT_TRUE(a && p);
        ASSERT_EQ(a->status, 200) << a->body;
        ASSERT_EQ(p->status, 200) << p->body;
        EXPECT_EQ(a->get_header_value("X-Probe-Cache"), "computed");
        EXPECT_EQ(p->get_header_value("X-Probe-Cache"), "computed");
        EXPECT_EQ(body(a)["coefficients"], threejs["coefficients"]);
        EXPECT_EQ(body(p)["coefficients"], paper["coefficients"]);
        EXPECT_EQ(metric(s, "probe_cache_corrupt_total"), 2.0);
        EXPECT_EQ(metric(s, "probe_computations_total{outcome=\"ok\"}"), 2.0);
        // Rewritten whole: the next lookups are hits again.
        EXPECT_EQ(c->Get(("/v1/probes/" + id).c_str())->get_header_value("X-Probe-Cache"),
                  "memory");
    }
}

// Previews through the real EGL renderer: a PNG of the asked size, cached (the second answer
// comes from the cache with the same strong ETag), 400 past 2048 px, and a parallel burst.
TEST_F(Server, PreviewsRenderAndAreCached) {
    auto& s = start();
    auto c = s.client();
    auto up = post(s, makeHdr(64, 32, 9));
    ASSERT_EQ(up->status, 201);
    const std::string id = body(up)["id"];
    const std::string url = "/v1/probes/" + id + "/preview.png?size=48&exposure=-1&tonemap=aces";
    const auto t0 = std::chrono::steady_clock::now();
    auto first = c->Get(url.c_str());
    const auto t1 = std::chrono::steady_clock::now();
    auto second = c->Get(url.c_str());
    const auto t2 = std::chrono::steady_clock::now();
    ASSERT_TRUE(first && second);
    ASSERT_EQ(first->status, 200) << first->body;
    EXPECT_EQ(first->get_header_value("Content-Type"), "image/png");
    EXPECT_EQ(first->body.substr(1, 3), "PNG");
    EXPECT_EQ(second->body, first->body);
    EXPECT_EQ(second->get_header_value("ETag"), first->get_header_value("ETag"));
    EXPECT_EQ(second->get_header_value("X-Probe-Cache"), "memory");
    std::cout << "preview first " << std::chrono::duration<double, std::milli>(t1 - t0).count()
              << " ms, cached " << std::chrono::duration<double, std::milli>(t2 - t1).count()
              << " ms\n";
    auto bg = c->Get(("/v1/probes/" + id + "/preview.png?size=32&background=1").c_str());
    ASSERT_TRUE(bg);
    EXPECT_EQ(bg->status, 200) << bg->body;
    expectError(c->Get(("/v1/probes/" + id + "/preview.png?size=2049").c_str()), 400,
                "bad_parameter");
    expectError(c->Get(("/v1/probes/" + id + "/preview.png?tonemap=reinhard").c_str()), 400,
                "bad_parameter");
    std::vector<std::thread> burst;
    std::vector<int> codes(8, 0);
    for (int i = 0; i < 8; ++i)
        burst.emplace_back([&, i] {
            auto r = s.client()->Get(
                ("/v1/probes/" + id + "/preview.png?size=" + std::to_string(40 + i)).c_str());
            codes[i] = r ? r->status : -1;
        });
    for (auto& t : burst) t.join();
    for (int code : codes) EXPECT_EQ(code, 200);
}

// A preview without the background is drawn from the probe's result alone: it renders with
// the stored image gone from the cache, while background=1, which decodes that image, answers
// 404 and asks for the upload again.
TEST_F(Server, PreviewWithoutTheBackgroundNeedsNoImage) {
    auto& s = start();
    auto c = s.client();
    auto up = post(s, makeHdr(64, 32, 19));
    ASSERT_EQ(up->status, 201);
    const std::string id = body(up)["id"];
    const std::string name = probe::sha256Hex("bytes/" + id);
    const fs::path image = dir_ / "cache" / "objects" / name.substr(0, 2) / name;
    ASSERT_TRUE(fs::remove(image)) << image;
    auto sphere = c->Get(("/v1/probes/" + id + "/preview.png?size=32").c_str());
    ASSERT_TRUE(sphere);
    EXPECT_EQ(sphere->status, 200) << sphere->body;
    EXPECT_EQ(sphere->body.substr(1, 3), "PNG");
    expectError(c->Get(("/v1/probes/" + id + "/preview.png?size=32&background=1").c_str()), 404,
                "probe_not_found");
}

// sun=1 reaches the renderer: the gallery's rooitou_park has a sun, and its sun=1 preview
// (residual SH plus the sun) is another image, with another ETag, than the SH-only one; the
// pixels themselves are checked against the formula in tests/render.
TEST_F(Server, SunPreviewIsLitByTheResidualAndTheSun) {
    auto& s = start();
    auto c = s.client();
    auto up = post(s, readFile(fs::path(PROBE_WEB_PROBES_DIR) / "rooitou_park.hdr"), "?sun=1");
    ASSERT_TRUE(up);
    ASSERT_EQ(up->status, 201) << up->body;
    const json doc = body(up);
    ASSERT_TRUE(doc.contains("sun") && doc["sun"].is_object()) << doc.dump();
    const std::string id = doc["id"];
    const std::string base = "/v1/probes/" + id + "/preview.png?size=64&exposure=auto";
    auto plain = c->Get((base + "&sun=0").c_str());
    auto lit = c->Get((base + "&sun=1").c_str());
    ASSERT_TRUE(plain && lit);
    ASSERT_EQ(plain->status, 200) << plain->body;
    ASSERT_EQ(lit->status, 200) << lit->body;
    EXPECT_EQ(lit->get_header_value("Content-Type"), "image/png");
    EXPECT_EQ(lit->body.substr(1, 3), "PNG");
    EXPECT_NE(lit->body, plain->body);
    EXPECT_NE(lit->get_header_value("ETag"), plain->get_header_value("ETag"));
    expectError(c->Get((base + "&sun=2").c_str()), 400, "bad_parameter");
}

// Without EGL (--renderer none) previews answer 503 with a JSON error and everything else
// keeps working; /healthz says why.
TEST_F(Server, PreviewsWithoutRendererAnswer503) {
    auto& s = start({"--renderer", "none"});
    auto c = s.client();
    auto up = post(s, makeHdr(64, 32, 9));
    ASSERT_EQ(up->status, 201);
    const std::string id = body(up)["id"];
    expectError(c->Get(("/v1/probes/" + id + "/preview.png?size=64").c_str()), 503,
                "renderer_unavailable");
    auto doc = c->Get(("/v1/probes/" + id + "?frame=paper").c_str());
    ASSERT_TRUE(doc);
    EXPECT_EQ(doc->status, 200);
    json h = body(c->Get("/healthz"));
    EXPECT_NE(h["renderer"].get<std::string>().find("unavailable"), std::string::npos);
    EXPECT_EQ(h["status"], "ok");
}

TEST_F(Server, HealthzMetricsAndAccessLog) {
    auto& s = start();
    auto c = s.client();
    // The renderer starts in the background once the server listens: "starting", then "ok".
    EXPECT_EQ(settledRenderer(s.port()), "ok");  // real EGL (llvmpipe here)
    auto h = c->Get("/healthz");
    ASSERT_TRUE(h);
    json j = body(h);
    EXPECT_EQ(j["status"], "ok");
    EXPECT_EQ(j["cache"]["writable"], true);
    EXPECT_EQ(j["renderer"], "ok");
    auto up = post(s, makeHdr(64, 32, 9));
    ASSERT_EQ(up->status, 201);
    const std::string id = body(up)["id"];
    expectError(c->Get("/v1/probes/xyz/preview.png"), 400, "invalid_id");
    expectError(c->Get(("/v1/probes/" + std::string(64, 'b') + "/preview.png").c_str()), 404);
    expectError(c->Post(("/v1/probes/" + id + "/preview.png").c_str(), "x", "text/plain"), 405);
    // Requests are counted once their response is written: wait for the POST to show.
    httplib::Result m = c->Get("/metrics");
    for (int i = 0; i < 250 && m && m->body.find("status=\"201\"") == std::string::npos; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        m = c->Get("/metrics");
    }
    ASSERT_TRUE(m);
    EXPECT_NE(m->get_header_value("Content-Type").find("text/plain"), std::string::npos);
    for (const char* needle :
         {"# TYPE probe_http_requests_total counter",
          "probe_http_requests_total{route=\"/v1/probes\",method=\"POST\",status=\"201\"} 1",
          "probe_http_request_duration_seconds_bucket{route=\"/healthz\",le=\"+Inf\"}",
          "# TYPE probe_decode_seconds histogram", "probe_projection_seconds_count 1",
          "probe_cache_misses_total", "probe_cache_bytes{tier=\"disk\"}",
          "probe_cache_hits_total{tier=\"memory\"}"})
        EXPECT_NE(m->body.find(needle), std::string::npos) << needle;
    // One JSON line per request on stderr.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::string text = s.log();
    text.erase(text.rfind('\n') + 1);  // only whole lines: the server may be mid-write
    std::istringstream log(text);
    int requests = 0;
    for (std::string line; std::getline(log, line);) {
        json l = json::parse(line);  // every line is JSON
        if (l.value("msg", "") != "request") continue;
        ++requests;
        EXPECT_TRUE(l.contains("status") && l.contains("ms") && l.contains("path"));
    }
    EXPECT_GE(requests, 3);
}

TEST(ServerCli, HelpAndUsageErrors) {
    auto run = [](const std::string& args, std::string& out) {
        std::string cmd = std::string(PROBE_SERVER_BIN) + " " + args + " 2>&1";
        FILE* p = popen(cmd.c_str(), "r");
        char buf[4096];
        out.clear();
        while (std::size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
        int status = pclose(p);
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    };
    std::string out;
    EXPECT_EQ(run("--help", out), 0);
    for (const char* o : {"--host", "--port", "--cache-dir", "--max-upload-mb", "--max-pixels",
                          "--threads", "--cache-mb", "--disk-cache-mb", "--queue", "--web-root"})
        EXPECT_NE(out.find(o), std::string::npos) << o;
    EXPECT_EQ(run("--frobnicate", out), 2);
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    EXPECT_NE(out.find("--frobnicate"), std::string::npos);
    EXPECT_EQ(run("--port banana", out), 2);
}

// model=auto over HTTP: the upload answers the chosen model (rooitou_park at 0.05: order 2 +
// sun) with the `model` block; max_error is part of the cache key (0.5 lets order 2 alone
// through, without a sun); model=fixed is the plain answer again; bad values and order/sun
// given with model=auto answer 400 bad_parameter and store nothing.
TEST_F(Server, AutoModelChoosesWithinMaxError) {
    auto& s = start();
    auto c = s.client();
    const std::string hdr = readFile(fs::path(PROBE_WEB_PROBES_DIR) / "rooitou_park.hdr");
    const std::string id = probe::sha256Hex(hdr);
    expectError(post(s, hdr, "?model=auto&order=1"), 400, "bad_parameter");
    expectError(post(s, hdr, "?max_error=0.05"), 400, "bad_parameter");
    expectError(c->Get(("/v1/probes/" + id).c_str()), 404, "probe_not_found");
    auto up = post(s, hdr, "?model=auto&max_error=0.05");
    ASSERT_TRUE(up);
    ASSERT_EQ(up->status, 201) << up->body;
    const json doc = body(up);
    ASSERT_TRUE(doc.contains("model")) << doc.dump();
    const json& m = doc["model"];
    EXPECT_EQ(m["chosen"]["order"], 2);
    EXPECT_EQ(m["chosen"]["sun"], true);
    EXPECT_EQ(m["met"], true);
    EXPECT_EQ(m["max_error"], 0.05);
    ASSERT_EQ(m["candidates"].size(), 3u);
    EXPECT_GT(m["candidates"][1]["irradiance_error"].get<double>(), 0.05);
    EXPECT_LE(m["candidates"][2]["irradiance_error"].get<double>(), 0.05);
    EXPECT_TRUE(doc["sun"].is_object());
    EXPECT_TRUE(doc["residual"].is_object());
    EXPECT_EQ(doc["order"], 2);

    // The same probe asked as a fixed request of that model: the same coefficients and sun.
    const json fixedSun = body(c->Get(("/v1/probes/" + id + "?model=fixed&sun=1").c_str()));
    EXPECT_EQ(fixedSun["coefficients"], doc["coefficients"]);
    EXPECT_EQ(fixedSun["sun"], doc["sun"]);
    EXPECT_FALSE(fixedSun.contains("model"));

    // Another max_error is another answer (the cache key holds it).
    auto loose = c->Get(("/v1/probes/" + id + "?model=auto&max_error=0.5").c_str());
    ASSERT_EQ(loose->status, 200) << loose->body;
    const json looseDoc = body(loose);
    EXPECT_EQ(looseDoc["model"]["chosen"]["sun"], false);
    EXPECT_EQ(looseDoc["model"]["chosen"]["order"], 2);
    EXPECT_FALSE(looseDoc.contains("sun"));
    EXPECT_NE(loose->get_header_value("ETag"), up->get_header_value("ETag"));
    // The stored parameters are model=auto&max_error=0.05: a GET with none answers that again.
    const json again = body(c->Get(("/v1/probes/" + id).c_str()));
    EXPECT_EQ(again["model"]["chosen"]["sun"], true);
    EXPECT_EQ(again["coefficients"], doc["coefficients"]);
    const json plain = body(c->Get(("/v1/probes/" + id + "?model=fixed").c_str()));
    EXPECT_FALSE(plain.contains("model"));
    EXPECT_FALSE(plain.contains("sun"));
    // order (or sun) over the stored model=auto is a fixed request of that order.
    const json one = body(c->Get(("/v1/probes/" + id + "?order=1").c_str()));
    EXPECT_FALSE(one.contains("model"));
    EXPECT_EQ(one["order"], 1);

    const std::string base = "/v1/probes/" + id + "?";
    for (const char* bad : {"model=best", "model=auto&max_error=0", "model=auto&max_error=1.5",
                            "model=auto&max_error=nan", "model=auto&max_error=x",
                            "model=auto&sun=1", "model=auto&order=2", "model=fixed&max_error=0.1"})
        expectError(c->Get((base + bad).c_str()), 400, "bad_parameter");
}
