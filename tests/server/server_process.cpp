#include "server_process.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <grp.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

namespace probe::test {
namespace fs = std::filesystem;

int freePort() {
    int s = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    socklen_t len = sizeof addr;
    int port = 0;
    if (::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
        ::getsockname(s, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
        port = ntohs(addr.sin_port);
    ::close(s);
    return port;
}

namespace {
std::unique_ptr<httplib::Client> quickClient(int port) {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port);
    c->set_connection_timeout(2, 0);
    c->set_read_timeout(30, 0);
    c->set_write_timeout(30, 0);
    return c;
}
}  // namespace

double metric(int port, const std::string& series) {
    auto r = quickClient(port)->Get("/metrics");
    if (!r) return -1;
    std::size_t at = 0;
    while ((at = r->body.find(series + " ", at)) != std::string::npos) {
        if (at == 0 || r->body[at - 1] == '\n') return std::stod(r->body.substr(at + series.size()));
        at += series.size();
    }
    return 0;
}

nlohmann::json healthz(int port) {
    auto r = quickClient(port)->Get("/healthz");
    if (!r || r->status != 200) return nlohmann::json();
    return nlohmann::json::parse(r->body, nullptr, false);
}

std::string settledRenderer(int port, std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    std::string status = "no answer";
    for (;;) {
        const nlohmann::json h = healthz(port);
        if (h.is_object() && h.contains("renderer") && h["renderer"].is_string()) {
            status = h["renderer"].get<std::string>();
            if (status != "starting") return status;
        }
        if (std::chrono::steady_clock::now() >= until) return status;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

int connectTo(int port) {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        ::close(fd);
        return -1;
    }
    return fd;
}

bool sendAll(int fd, const std::string& data) {
    std::size_t done = 0;
    while (done < data.size()) {
        ssize_t n = ::send(fd, data.data() + done, data.size() - done, MSG_NOSIGNAL);
        if (n <= 0) return false;
        done += static_cast<std::size_t>(n);
    }
    return true;
}

fs::path makeTempDir(const std::string& prefix) {
    std::string tmpl = (fs::temp_directory_path() / (prefix + "-XXXXXX")).string();
    return mkdtemp(tmpl.data());
}

ServerProcess::ServerProcess(const fs::path& cacheDir, std::vector<std::string> extra,
                             std::optional<uid_t> runAs) {
    port_ = freePort();
    logPath_ = cacheDir.parent_path() / (cacheDir.filename().string() + ".server.log");
    std::vector<std::string> args = {PROBE_SERVER_BIN, "--host",      "127.0.0.1",
                                     "--port",         std::to_string(port_), "--cache-dir",
                                     cacheDir.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    if (runAs) {
        const fs::path copy = cacheDir.parent_path() / "probe-server";
        fs::copy_file(PROBE_SERVER_BIN, copy, fs::copy_options::overwrite_existing);
        args[0] = copy.string();
    }
    pid_ = ::fork();
    if (pid_ == 0) {
        int fd = ::open(logPath_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
        if (fd >= 0) ::dup2(fd, 2);
        if (runAs && (::setgroups(0, nullptr) != 0 || ::setgid(*runAs) != 0 || ::setuid(*runAs) != 0))
            ::_exit(126);
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    for (int i = 0; i < 200 && alive(); ++i) {
        httplib::Client c("127.0.0.1", port_);
        c.set_connection_timeout(1, 0);
        if (auto res = c.Get("/healthz"); res && res->status == 200) {
            started_ = true;
            return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
}

ServerProcess::~ServerProcess() { stop(); }

std::unique_ptr<httplib::Client> ServerProcess::client() const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port_);
    c->set_read_timeout(60, 0);
    c->set_write_timeout(60, 0);
    return c;
}

bool ServerProcess::alive() const {
    if (pid_ <= 0) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == 0) return true;
    pid_ = -1;
    return false;
}

int ServerProcess::stop() {
    stopped_ = true;
    if (pid_ <= 0) return -1;
    ::kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 600; ++i) {  // 15 s
        pid_t r = ::waitpid(pid_, &status, WNOHANG);
        if (r == pid_) {
            pid_ = -1;
            return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return -1;
}

void ServerProcess::signal(int sig) const {
    if (pid_ > 0) ::kill(pid_, sig);
}

int ServerProcess::waitExit(std::chrono::milliseconds limit) {
    if (pid_ <= 0) return -1;
    const auto end = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (std::chrono::steady_clock::now() < end) {
        if (::waitpid(pid_, &status, WNOHANG) == pid_) {
            pid_ = -1;
            stopped_ = true;
            return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return -1;
}

void ServerProcess::kill9() {
    stopped_ = true;
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
}

std::string ServerProcess::log() const {
    std::ifstream in(logPath_);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string makeHdr(int width, int height, int seed) {
    const std::filesystem::path dir = makeTempDir("probe-img");
    const std::filesystem::path file = dir / "probe.hdr";
    std::vector<float> px(std::size_t(width) * std::size_t(height) * 3);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            float* p = &px[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3];
            const float up = 1.0f - float(y) / float(height);
            p[0] = 0.2f + up + 0.01f * float(seed % 97);
            p[1] = 0.3f + 0.5f * up + 0.001f * float(x);
            p[2] = 0.5f + 0.25f * float(seed % 7);
        }
    auto out = OIIO::ImageOutput::create(file.string());
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::FLOAT);
    EXPECT_TRUE(out && out->open(file.string(), spec));
    out->write_image(OIIO::TypeDesc::FLOAT, px.data());
    out->close();
    std::ifstream in(file, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::filesystem::remove_all(dir);
    return bytes;
}

}  // namespace probe::test
