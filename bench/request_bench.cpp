// request-bench: uploads through a real probe-server over real HTTP on loopback, per format,
// uncached (every run other bytes, so every run decodes, projects and stores) and cached (the
// same bytes again: 200 from the cache). Prints the server's timings_ms stages and the
// client's wall time (connect to the last byte of the answer, one connection per request, as
// curl does), medians of --runs runs, and the server's minor page faults per request. Each
// --server is a probe-server binary started here with a fresh cache (the defaults otherwise:
// disk store, fsynced writes); several of them run interleaved in the same loop, so that the
// load on the machine hits all alike. Each --query is a row of its own per input and server, in
// the same loop (default: the default answer, sun=1, precision=double and
// model=auto&max_error=0.05),
// with its ratio to the first.
//   request-bench [--server LABEL=PATH]... [--probe FILE.hdr] [--runs N] [--tmp DIR]
//                 [--inputs hdr,piz,dwab,pfm,png] [--query QUERY]...
// Inputs: the 1k Poly Haven HDR from the shared probes; from it, at run time, a 2k half PIZ and
// a 1k half DWAB OpenEXR and a 1k 16-bit PNG (oiiotool) and a 1k PFM (written here).
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "machine.h"
#include "pfm_writer.h"
#include "probe/decode.h"
#include "timing.h"

namespace {

namespace fs = std::filesystem;
using probe::bench::Clock;
using probe::bench::median;
using probe::bench::msSince;
using Bytes = std::string;

Bytes readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return Bytes((std::istreambuf_iterator<char>(in)), {});
}

bool run(const std::string& command) {
    return std::system((command + " > /dev/null 2>&1").c_str()) == 0;
}

// ---------------------------------------------------------------- HTTP over loopback

int connectTo(int port) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return -1;
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        ::close(fd);
        return -1;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return fd;
}

struct Answer {
    int status = 0;
    std::string body;
    double wallMs = 0.0;
};

// One request on a new connection; the wall time runs from connect() to the last body byte.
std::optional<Answer> request(int port, const std::string& method, const std::string& target,
                              const Bytes& body) {
    const auto t0 = Clock::now();
    const int fd = connectTo(port);
    if (fd < 0) return std::nullopt;
    std::string head = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n";
    if (!body.empty())
        head += "Content-Type: application/octet-stream\r\nContent-Length: " +
                std::to_string(body.size()) + "\r\n";
    head += "Connection: close\r\n\r\n";
    auto sendAll = [&](const char* p, std::size_t n) {
        while (n > 0) {
            const ssize_t k = ::send(fd, p, n, MSG_NOSIGNAL);
            if (k <= 0) return false;
            p += k, n -= std::size_t(k);
        }
        return true;
    };
    if (!sendAll(head.data(), head.size()) || !sendAll(body.data(), body.size())) {
        ::close(fd);
        return std::nullopt;
    }
    std::string in;
    std::size_t headerEnd = std::string::npos, length = 0;
    char buf[65536];
    for (;;) {
        const ssize_t k = ::recv(fd, buf, sizeof buf, 0);
        if (k <= 0) break;
        in.append(buf, std::size_t(k));
        if (headerEnd == std::string::npos) {
            headerEnd = in.find("\r\n\r\n");
            if (headerEnd == std::string::npos) continue;
            headerEnd += 4;
            std::string lower = in.substr(0, headerEnd);
            std::transform(lower.begin(), lower.end(), lower.begin(),
                           [](unsigned char c) { return char(std::tolower(c)); });
            const std::size_t cl = lower.find("\r\ncontent-length:");
            if (cl != std::string::npos)
                length = std::strtoull(lower.c_str() + cl + 17, nullptr, 10);
        }
        if (headerEnd != std::string::npos && in.size() >= headerEnd + length) break;
    }
    Answer a;
    a.wallMs = msSince(t0);
    ::close(fd);
    if (headerEnd == std::string::npos || in.size() < headerEnd + length || in.size() < 12)
        return std::nullopt;
    a.status = std::atoi(in.c_str() + 9);
    a.body = in.substr(headerEnd, length);
    return a;
}

// ---------------------------------------------------------------- servers

int freePort() {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    socklen_t len = sizeof addr;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    ::close(fd);
    return ntohs(addr.sin_port);
}

struct Server {
    std::string label, path;
    int port = 0;
    pid_t pid = -1;
};

bool start(Server& s, const std::string& cacheDir) {
    s.port = freePort();
    const std::string port = std::to_string(s.port);
    s.pid = ::fork();
    if (s.pid == 0) {
        const int devnull = ::open("/dev/null", O_WRONLY);
        ::dup2(devnull, 1);
        ::dup2(devnull, 2);
        ::execl(s.path.c_str(), s.path.c_str(), "--host", "127.0.0.1", "--port", port.c_str(),
                "--cache-dir", cacheDir.c_str(), "--renderer", "none", "--access-log", "off",
                static_cast<char*>(nullptr));
        ::_exit(127);
    }
    for (int i = 0; i < 400; ++i) {
        if (auto a = request(s.port, "GET", "/healthz", {}); a && a->status == 200) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
    return false;
}

void stop(Server& s) {
    if (s.pid <= 0) return;
    ::kill(s.pid, SIGTERM);
    ::waitpid(s.pid, nullptr, 0);
    s.pid = -1;
}

// Minor page faults of the process so far (/proc/PID/stat, field 10).
double minorFaults(pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string stat((std::istreambuf_iterator<char>(in)), {});
    const std::size_t close = stat.rfind(')');
    if (close == std::string::npos) return 0.0;
    std::size_t at = close + 2;  // field 3 onwards
    for (int field = 3; field < 10 && at != std::string::npos; ++field) at = stat.find(' ', at) + 1;
    return std::strtod(stat.c_str() + at, nullptr);
}

// ---------------------------------------------------------------- inputs, each run other bytes

// The bytes of run `n` of one input: the same image, other bytes, so another probe id.
using Variant = Bytes (*)(const Bytes& base, int n);

// Radiance: a comment line after the magic line.
Bytes radianceVariant(const Bytes& base, int n) {
    const std::size_t eol = base.find('\n') + 1;
    return base.substr(0, eol) + "# request-bench " + std::to_string(n) + "\n" + base.substr(eol);
}

// OpenEXR: the digits of the placeholder written into the header's comments attribute (the same
// length, so every offset stays).
constexpr const char* kExrPlaceholder = "request-bench-000000";
Bytes exrVariant(const Bytes& base, int n) {
    Bytes out = base;
    const std::size_t at = out.find(kExrPlaceholder);
    if (at == Bytes::npos) return {};
    char digits[8];
    std::snprintf(digits, sizeof digits, "%06d", n % 1000000);
    out.replace(at + std::strlen(kExrPlaceholder) - 6, 6, digits);
    return out;
}

// PNG: a tEXt chunk after IHDR (8-byte signature, IHDR: 4 + 4 + 13 + 4 bytes).
Bytes pngVariant(const Bytes& base, int n) {
    const std::string text = std::string("Comment") + '\0' + "request-bench " + std::to_string(n);
    Bytes chunk(4, '\0');
    const std::uint32_t len = std::uint32_t(text.size());
    for (int i = 0; i < 4; ++i) chunk[std::size_t(i)] = char((len >> (24 - 8 * i)) & 0xff);
    const std::string typed = "tEXt" + text;
    chunk += typed;
    const uLong crc = ::crc32(0L, reinterpret_cast<const Bytef*>(typed.data()), uInt(typed.size()));
    for (int i = 0; i < 4; ++i) chunk += char((crc >> (24 - 8 * i)) & 0xff);
    const std::size_t afterIhdr = 8 + 25;
    return base.substr(0, afterIhdr) + chunk + base.substr(afterIhdr);
}

// PFM: the lowest mantissa bits of the first float (bits of the run number).
Bytes pfmVariant(const Bytes& base, int n) {
    Bytes out = base;
    std::size_t at = 0;
    for (int lines = 0; lines < 3; ++lines) at = out.find('\n', at) + 1;
    out[at] = char((static_cast<unsigned char>(out[at]) & 0xc0) | (n & 0x3f));
    out[at + 1] = char((static_cast<unsigned char>(out[at + 1]) & 0xf0) | ((n >> 6) & 0x0f));
    return out;
}

struct Input {
    std::string tag, name;
    Bytes bytes;
    Variant variant;
};

// ---------------------------------------------------------------- measurement

const char* kStages[] = {"decode", "project", "derive", "hash", "store", "json", "total"};
constexpr int kStageCount = 7;

struct Samples {
    std::vector<double> stage[kStageCount];
    std::vector<double> wall;
    double faults = 0.0;
    int requests = 0, wrongStatus = 0;
};

void record(Samples& s, const Answer& a, int wantStatus, bool stages) {
    ++s.requests;
    if (a.status != wantStatus) {
        ++s.wrongStatus;
        return;
    }
    s.wall.push_back(a.wallMs);
    if (!stages) return;
    const nlohmann::json doc = nlohmann::json::parse(a.body, nullptr, false);
    if (!doc.is_object() || !doc.contains("timings_ms")) return;
    for (int i = 0; i < kStageCount; ++i)
        s.stage[i].push_back(doc["timings_ms"].value(kStages[i], 0.0));
}

// "default" for the empty query.
std::string queryLabel(const std::string& query) { return query.empty() ? "default" : query; }

std::string target(const std::string& query) {
    return query.empty() ? "/v1/probes" : "/v1/probes?" + query;
}

void printRow(const std::string& label, const Samples& s, bool stages) {
    std::printf("| %s |", label.c_str());
    for (int i = 0; i < kStageCount; ++i) {
        if (stages)
            std::printf(i == kStageCount - 1 ? " **%.2f** |" : " %.2f |", median(s.stage[i]));
        else
            std::printf(" |");
    }
    std::printf(" **%.2f** | %.0f |", median(s.wall), s.requests ? s.faults / s.requests : 0.0);
    if (s.wrongStatus) std::printf(" %d answers of another status", s.wrongStatus);
    std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
    std::string probe = std::string(PROBE_SHARED_DIR) + "/probes/polyhaven/venice_sunset_1k.hdr";
    std::string tmp = (fs::temp_directory_path() / "request-bench").string();
    int runs = 15;
    std::vector<Server> servers;
    std::string only = "hdr,piz,dwab,pfm,png";
    std::vector<std::string> queries;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--probe" && i + 1 < argc) {
            probe = argv[++i];
        } else if (a == "--runs" && i + 1 < argc) {
            runs = std::max(1, std::atoi(argv[++i]));
        } else if (a == "--tmp" && i + 1 < argc) {
            tmp = argv[++i];
        } else if (a == "--inputs" && i + 1 < argc) {
            only = argv[++i];
        } else if (a == "--query" && i + 1 < argc) {
            queries.push_back(argv[++i]);
        } else if (a == "--server" && i + 1 < argc) {
            const std::string v = argv[++i];
            const std::size_t eq = v.find('=');
            if (eq == std::string::npos) {
                std::fprintf(stderr, "request-bench: --server LABEL=PATH\n");
                return 2;
            }
            servers.push_back({v.substr(0, eq), v.substr(eq + 1)});
        } else {
            std::fprintf(stderr,
                         "usage: request-bench [--server LABEL=PATH]... [--probe FILE.hdr] "
                         "[--runs N] [--tmp DIR] [--inputs hdr,piz,dwab,pfm,png] "
                         "[--query QUERY]...\n");
            return 2;
        }
    }
    if (queries.empty()) queries = {"", "sun=1", "precision=double", "model=auto&max_error=0.05"};
    if (servers.empty()) {
        const fs::path self = fs::read_symlink("/proc/self/exe");
        servers.push_back({"this build", (self.parent_path() / "probe-server").string()});
    }
    const Bytes hdr = readFile(probe);
    if (hdr.empty()) {
        std::fprintf(stderr, "request-bench: cannot read %s (the shared probes)\n", probe.c_str());
        return 1;
    }
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    const std::string q = "'" + probe + "'";
    const std::string comment = std::string(" --attrib comments ") + kExrPlaceholder;
    auto wanted = [&](const char* tag) {
        return ("," + only + ",").find("," + std::string(tag) + ",") != std::string::npos;
    };
    std::vector<Input> inputs;
    if (wanted("hdr")) inputs.push_back({"hdr", "1k Radiance HDR (RLE)", hdr, radianceVariant});
    if (wanted("piz") && run("oiiotool " + q + " --resize 2048x1024 -d half --compression piz" +
                             comment + " -o " + tmp + "/piz2k.exr"))
        inputs.push_back(
            {"piz", "2k OpenEXR, half, PIZ", readFile(tmp + "/piz2k.exr"), exrVariant});
    if (wanted("dwab") && run("oiiotool " + q + " -d half --compression dwab" + comment + " -o " +
                              tmp + "/dwab1k.exr"))
        inputs.push_back(
            {"dwab", "1k OpenEXR, half, DWAB", readFile(tmp + "/dwab1k.exr"), exrVariant});
    if (wanted("pfm")) {
        probe::DecodeOptions o;
        const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(hdr.data()),
                                                  hdr.size());
        probe_bench::writePfm(tmp + "/probe.pfm", probe::decodeImage(bytes, o).image);
        inputs.push_back({"pfm", "1k PFM", readFile(tmp + "/probe.pfm"), pfmVariant});
    }
    if (wanted("png") &&
        run("oiiotool " + q + " --colorconvert linear sRGB -d uint16 -o " + tmp + "/png16.png"))
        inputs.push_back({"png", "1k PNG, 16-bit", readFile(tmp + "/png16.png"), pngVariant});

    for (std::size_t i = 0; i < servers.size(); ++i) {
        if (!fs::exists(servers[i].path) ||
            !start(servers[i], tmp + "/cache" + std::to_string(i))) {
            std::fprintf(stderr, "request-bench: %s (%s) did not start\n", servers[i].label.c_str(),
                         servers[i].path.c_str());
            for (Server& s : servers) stop(s);
            return 1;
        }
    }
    double load[3] = {0, 0, 0};
    std::ifstream("/proc/loadavg") >> load[0] >> load[1] >> load[2];
    std::printf(
        "# request-bench\n\nMachine: %s, %u hardware threads, load average %.2f %.2f %.2f at the "
        "start. Medians of %d runs per row; every server started here with a fresh cache "
        "(defaults: disk store with fsync, memory LRU), the servers interleaved in one loop.\n\n",
        probe::bench::cpuModel().c_str(), std::thread::hardware_concurrency(), load[0], load[1],
        load[2], runs);
    std::printf(
        "| input, server | decode | project | derive | hash | store | json | total | client "
        "wall | faults/request |\n|---|---|---|---|---|---|---|---|---|---|\n");
    int serial = 0;
    // Per input, server and query: uncached and cached samples ([server][query]).
    struct Measured {
        std::string name;
        std::vector<std::vector<Samples>> uncached, cached;
    };
    std::vector<Measured> measured;
    const std::size_t Q = queries.size();
    for (const Input& in : inputs) {
        Measured m{in.name, std::vector<std::vector<Samples>>(servers.size(), std::vector<Samples>(Q)),
                   std::vector<std::vector<Samples>>(servers.size(), std::vector<Samples>(Q))};
        // Warm-up: one upload each (its bytes are then the cached re-POST's).
        const Bytes again = in.variant(in.bytes, ++serial);
        for (Server& s : servers)
            for (const std::string& query : queries)
                (void)request(s.port, "POST", target(query), again);
        for (int r = 0; r < runs; ++r) {
            for (std::size_t v = 0; v < Q; ++v) {
                const Bytes body = in.variant(in.bytes, ++serial);
                for (std::size_t i = 0; i < servers.size(); ++i) {
                    const double f0 = minorFaults(servers[i].pid);
                    if (auto a = request(servers[i].port, "POST", target(queries[v]), body))
                        record(m.uncached[i][v], *a, 201, true);
                    m.uncached[i][v].faults += minorFaults(servers[i].pid) - f0;
                }
                for (std::size_t i = 0; i < servers.size(); ++i) {
                    const double f0 = minorFaults(servers[i].pid);
                    if (auto a = request(servers[i].port, "POST", target(queries[v]), again))
                        record(m.cached[i][v], *a, 200, false);
                    m.cached[i][v].faults += minorFaults(servers[i].pid) - f0;
                }
            }
        }
        auto label = [&](std::size_t i, std::size_t v) {
            return servers[i].label + (Q > 1 ? ", " + queryLabel(queries[v]) : "");
        };
        for (std::size_t i = 0; i < servers.size(); ++i)
            for (std::size_t v = 0; v < Q; ++v)
                printRow(in.name + " (" + std::to_string(in.bytes.size() / 1000) +
                             " kB), uncached, " + label(i, v),
                         m.uncached[i][v], true);
        for (std::size_t i = 0; i < servers.size(); ++i)
            for (std::size_t v = 0; v < Q; ++v)
                printRow(in.name + ", cached re-POST, " + label(i, v), m.cached[i][v], false);
        measured.push_back(std::move(m));
    }
    if (Q > 1) {
        // Each query's medians over the first query's, per input and server (uncached).
        std::printf("\n| input, server, query | project / %s | total / %s | client wall / %s "
                    "|\n|---|---|---|---|\n",
                    queryLabel(queries[0]).c_str(), queryLabel(queries[0]).c_str(),
                    queryLabel(queries[0]).c_str());
        const int project = 1, total = kStageCount - 1;
        for (const Measured& m : measured)
            for (std::size_t i = 0; i < servers.size(); ++i)
                for (std::size_t v = 1; v < Q; ++v) {
                    const Samples &base = m.uncached[i][0], &s = m.uncached[i][v];
                    std::printf("| %s, %s, %s | %.2fx | %.2fx | %.2fx |\n", m.name.c_str(),
                                servers[i].label.c_str(), queryLabel(queries[v]).c_str(),
                                median(s.stage[project]) / median(base.stage[project]),
                                median(s.stage[total]) / median(base.stage[total]),
                                median(s.wall) / median(base.wall));
                }
    }
    std::ifstream("/proc/loadavg") >> load[0] >> load[1] >> load[2];
    std::printf(
        "\nLoad average at the end %.2f %.2f %.2f. Stages: the document's timings_ms (of the "
        "computation; a cached answer carries its first computation's). client wall: connect to "
        "the last byte of the answer, a new connection per request (no Expect: 100-continue). "
        "faults/request: the server's minor page faults during the request.\n",
        load[0], load[1], load[2]);
    for (Server& s : servers) stop(s);
    return 0;
}
