#include "batch.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "analysis.h"
#include "probe/error.h"

namespace probe::cli {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

// At most `budget` bytes of probes in flight; one probe larger than the budget waits for the
// others to finish, then runs alone.
class MemoryGate {
  public:
    explicit MemoryGate(std::uint64_t budget) : budget_(budget) {}
    void acquire(std::uint64_t bytes) {
        std::unique_lock lock(mutex_);
        freed_.wait(lock, [&] { return used_ == 0 || used_ + bytes <= budget_; });
        used_ += bytes;
    }
    void release(std::uint64_t bytes) {
        {
            std::lock_guard lock(mutex_);
            used_ -= bytes;
        }
        freed_.notify_all();
    }

  private:
    std::mutex mutex_;
    std::condition_variable freed_;
    const std::uint64_t budget_;
    std::uint64_t used_ = 0;
};

struct Outcome {
    bool ok = false;
    std::string line;  // the JSON line (stdout mode) or the error line
    std::string error;
};

std::string errorLine(const std::string& input, const std::string& code, const std::string& message) {
    nlohmann::ordered_json line;
    line["input"] = input;
    line["error"] = {{"code", code}, {"message", message}};
    return line.dump() + "\n";
}

Outcome runOne(const ProbeInput& input, const RequestParams& params, const BatchOptions& options) {
    Outcome o;
    try {
        const Analysis a = analyze(input, params);
        if (options.outputDir.empty()) {
            o.line = output(a, params, true, input.name);
        } else {
            writeFileAtomically((fs::path(options.outputDir) / outputName(input, params.format)).string(),
                                output(a, params, false));
        }
        o.ok = true;
    } catch (const Error& e) {
        o.line = errorLine(input.name, e.code(), e.what());
        o.error = e.what();
    } catch (const std::exception& e) {
        o.line = errorLine(input.name, "internal", e.what());
        o.error = e.what();
    }
    return o;
}

// "37/100 probes, 12.3/s, 5 s left" on one terminal line.
void drawProgress(std::size_t done, std::size_t total, double seconds) {
    const double rate = seconds > 0 ? double(done) / seconds : 0.0;
    const double left = rate > 0 ? double(total - done) / rate : 0.0;
    constexpr int kWidth = 24;
    const int filled = total ? int(kWidth * done / total) : kWidth;
    std::fprintf(stderr, "\r[%s%s] %zu/%zu probes, %.1f/s, %.0f s left ",
                 std::string(std::size_t(filled), '#').c_str(),
                 std::string(std::size_t(kWidth - filled), '.').c_str(), done, total, rate, left);
    std::fflush(stderr);
}

}  // namespace

std::string outputName(const ProbeInput& input, const std::string& format) {
    std::string stem = input.fromStdin ? "stdin" : fs::path(input.name).filename().string();
    if (!input.fromStdin && fs::path(stem).has_extension() && input.files.size() == 1)
        stem = fs::path(stem).stem().string();
    if (format == "json") return stem + ".json";
    if (format == "gltf") return stem + ".gltf";
    if (format == "glsl") return stem + ".glsl";
    return stem + "." + format + ".json";
}

int runBatch(const std::vector<ProbeInput>& probes, const RequestParams& params,
             const BatchOptions& options, bool encodingGiven) {
    const auto start = Clock::now();
    if (!options.outputDir.empty()) {
        std::error_code ec;
        fs::create_directories(options.outputDir, ec);
        if (ec) throw Error(ErrorKind::Internal, "write_failed",
                            "cannot create " + options.outputDir + ": " + ec.message());
    }
    const unsigned threads = std::max(1u, std::min<unsigned>(
        options.threads ? options.threads : std::thread::hardware_concurrency(),
        unsigned(probes.size())));
    const bool progress = !options.quiet && ::isatty(STDERR_FILENO);
    std::vector<std::optional<Outcome>> outcomes(probes.size());
    std::mutex mutex;  // outcomes, printing
    std::size_t printed = 0, done = 0, failed = 0;
    std::atomic<std::size_t> next{0};
    MemoryGate gate(options.memoryBudget);

    auto worker = [&] {
        for (std::size_t i = next++; i < probes.size(); i = next++) {
            const std::uint64_t bytes = memoryEstimate(probes[i]);
            gate.acquire(bytes);
            Outcome o = runOne(probes[i], paramsFor(probes[i], params, encodingGiven), options);
            gate.release(bytes);
            std::lock_guard lock(mutex);
            ++done;
            if (!o.ok) ++failed;
            outcomes[i] = std::move(o);
            // Lines in input order: each one as soon as all before it are out.
            for (; printed < outcomes.size() && outcomes[printed]; ++printed) {
                const Outcome& out = *outcomes[printed];
                if (options.outputDir.empty() || !out.ok) {
                    if (progress) std::fputs("\r\033[K", stderr);
                    std::fputs(out.line.c_str(), stdout);
                    std::fflush(stdout);
                }
                outcomes[printed]->line.clear();
            }
            if (progress)
                drawProgress(done, probes.size(),
                             std::chrono::duration<double>(Clock::now() - start).count());
        }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();

    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (progress) std::fputs("\r\033[K", stderr);
    if (!options.quiet)
        std::fprintf(stderr, "%zu probe%s, %zu failed, %.1f s\n", probes.size(),
                     probes.size() == 1 ? "" : "s", failed, seconds);
    return failed ? 3 : 0;
}

}  // namespace probe::cli
