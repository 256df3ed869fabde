// A real probe-server process for the HTTP tests: started on a free loopback port with its
// own arguments, waited for on /healthz, stopped with SIGTERM.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

namespace probe::test {

class ServerProcess {
public:
    // Starts PROBE_SERVER_BIN --host 127.0.0.1 --port <free> --cache-dir <cacheDir> <extra...>;
    // as user `runAs` when given (the test must be root to switch, and cacheDir's parent must be
    // that user's: the binary is copied there, since the user may not reach the build tree).
    ServerProcess(const std::filesystem::path& cacheDir, std::vector<std::string> extra = {},
                  std::optional<uid_t> runAs = std::nullopt);
    ~ServerProcess();
    ServerProcess(const ServerProcess&) = delete;
    ServerProcess& operator=(const ServerProcess&) = delete;

    bool started() const { return started_; }
    bool stopped() const { return stopped_; }  // stop() was called
    int port() const { return port_; }
    pid_t pid() const { return pid_; }  // -1 once reaped
    std::unique_ptr<httplib::Client> client() const;  // a fresh client (one per thread)
    bool alive() const;
    int stop();                 // SIGTERM, then the exit status (or -1)
    void signal(int sig) const;  // sends `sig`, waits for nothing
    // The exit status once it exits within `limit`; -1 if it is still running then (it is
    // left running) or was killed by a signal.
    int waitExit(std::chrono::milliseconds limit);
    void kill9();               // SIGKILL (a crash: no cleanup at all), then reaped
    std::string log() const;    // its stderr so far

private:
    mutable pid_t pid_ = -1;  // -1 once reaped
    int port_ = 0;
    bool started_ = false;
    bool stopped_ = false;
    std::filesystem::path logPath_;
};

int freePort();

// The value of one /metrics series of the server on `port`, e.g.
// probe_computations_total{outcome="ok"}; 0 when absent, -1 when it does not answer.
double metric(int port, const std::string& series);
inline double metric(const ServerProcess& s, const std::string& series) {
    return metric(s.port(), series);
}
// Its /healthz as JSON; null when it does not answer 200 with JSON.
nlohmann::json healthz(int port);
inline nlohmann::json healthz(const ServerProcess& s) { return healthz(s.port()); }
// Its /healthz "renderer" once it is no longer "starting" (the renderer starts in the
// background after the server listens): "ok", "unavailable: <why>", or "not built"; what it
// last said (or "no answer") when that takes longer than `timeout`. Polls, 10 ms apart.
std::string settledRenderer(int port, std::chrono::milliseconds timeout = std::chrono::seconds(60));
inline std::string settledRenderer(const ServerProcess& s) { return settledRenderer(s.port()); }

// A raw TCP connection to 127.0.0.1:port (for clients httplib::Client cannot be); -1 if refused.
int connectTo(int port);
// Sends all of `data`; false when the peer closed or reset.
bool sendAll(int fd, const std::string& data);
std::filesystem::path makeTempDir(const std::string& prefix);

// A small float Radiance .hdr written by OpenImageIO: a sky brighter at the top, `seed` makes
// the bytes (and so the probe id) unique.
std::string makeHdr(int width, int height, int seed);

}  // namespace probe::test
