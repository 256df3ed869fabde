// The render-thread pool (pool_renderer.h): each thread creates its GLES context and preview
// pass once, then takes jobs from a shared queue until the renderer is destroyed.
#include "probe/render/renderer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include "egl_display.h"
#include "gl_context.h"
#include "pool_renderer.h"
#include "preview_pass.h"

namespace probe::render {
namespace {

using Clock = std::chrono::steady_clock;

double msBetween(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
}

struct Job {
    PreviewRequest request;
    std::promise<RenderResult> promise;
    Clock::time_point queued;
};

struct ThreadStart {
    std::string error;  // empty: the thread renders
    std::string description;
    double ms = 0.0;
};

std::future<RenderResult> ready(RenderResult result) {
    std::promise<RenderResult> promise;
    promise.set_value(std::move(result));
    return promise.get_future();
}

class PoolRenderer final : public Renderer {
public:
    explicit PoolRenderer(const RendererOptions& options);
    ~PoolRenderer() override;

    bool available() const override { return contexts_ > 0; }
    std::string unavailableReason() const override { return reason_; }
    std::string description() const override { return description_; }
    RendererStartup startup() const override { return startup_; }
    RendererStats stats() const override;
    std::future<RenderResult> render(PreviewRequest request) override;

private:
    void run(int index, std::promise<ThreadStart> started);
    void serve(int index, detail::PreviewPass& pass);
    bool start(const RendererOptions& options);

    const detail::EglDisplay& display_;
    RendererOptions options_;
    std::string reason_, description_;
    RendererStartup startup_;
    std::vector<std::thread> threads_;
    std::atomic<int> contexts_{0};
    std::atomic<std::size_t> rendered_{0}, failed_{0};
    std::atomic<std::size_t> uploads_{0};

    mutable std::mutex mutex_;
    std::condition_variable wake_;
    std::deque<Job> queue_;
    bool stopping_ = false;
};

PoolRenderer::PoolRenderer(const RendererOptions& options)
    : display_(detail::sharedDisplay(options.platform)), options_(options) {
    auto begin = Clock::now();
    startup_.displayMs = display_.openMs;
    if (display_.display == EGL_NO_DISPLAY) {
        reason_ = display_.error;
    } else if (options.threads < 1 || options.threads > 64) {
        reason_ = "threads must be in 1..64, got " + std::to_string(options.threads);
    } else {
        start(options);
    }
    startup_.totalMs = msBetween(begin, Clock::now());
}

// Starts the threads and waits until each has its context (or has given up).
bool PoolRenderer::start(const RendererOptions& options) {
    std::vector<std::future<ThreadStart>> starts;
    for (int i = 0; i < options.threads; ++i) {
        std::promise<ThreadStart> started;
        starts.push_back(started.get_future());
        threads_.emplace_back(&PoolRenderer::run, this, i, std::move(started));
    }
    for (auto& start : starts) {
        ThreadStart s = start.get();
        startup_.contextMs = std::max(startup_.contextMs, s.ms);
        if (s.error.empty()) description_ = s.description;
        else if (reason_.empty()) reason_ = s.error;
    }
    if (contexts_ > 0) reason_.clear();
    return contexts_ > 0;
}

PoolRenderer::~PoolRenderer() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stopping_ = true;
    }
    wake_.notify_all();
    for (std::thread& thread : threads_) thread.join();
    for (Job& job : queue_) {  // left when every context failed late
        job.promise.set_value(RenderResult::failure(RenderStatus::Unavailable, "renderer stopped"));
    }
}

void PoolRenderer::run(int index, std::promise<ThreadStart> started) {
    auto begin = Clock::now();
    ThreadStart start;
    std::unique_ptr<detail::GlContext> context = detail::GlContext::createCurrent(display_, start.error);
    std::unique_ptr<detail::PreviewPass> pass;
    if (context) pass = detail::PreviewPass::create(options_.texturesPerContext, options_.pngCompression, start.error);
    start.ms = msBetween(begin, Clock::now());
    if (!pass) {
        started.set_value(std::move(start));
        return;  // `context` is released on this thread
    }
    start.description = context->renderer() + " | " + context->version() + " | " + display_.platform;
    ++contexts_;
    started.set_value(std::move(start));
    serve(index, *pass);
    pass.reset();  // GL objects go while the context is still current
    --contexts_;
}

void PoolRenderer::serve(int index, detail::PreviewPass& pass) {
    for (;;) {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
        if (queue_.empty()) return;  // stopping, nothing left
        Job job = std::move(queue_.front());
        queue_.pop_front();
        lock.unlock();

        double queueMs = msBetween(job.queued, Clock::now());
        RenderResult result;
        try {
            std::size_t before = pass.textureUploads();
            result = pass.render(job.request);
            uploads_ += pass.textureUploads() - before;
        } catch (const std::exception& e) {
            result = RenderResult::failure(RenderStatus::Failed, std::string("render: ") + e.what());
        }
        result.timings.queueMs = queueMs;
        result.context = index;
        ++(result.ok() ? rendered_ : failed_);
        job.promise.set_value(std::move(result));
    }
}

std::future<RenderResult> PoolRenderer::render(PreviewRequest request) {
    if (!available()) {
        ++failed_;
        return ready(RenderResult::failure(RenderStatus::Unavailable, "renderer unavailable: " + reason_));
    }
    if (std::string error = validatePreviewRequest(request); !error.empty()) {
        ++failed_;
        return ready(RenderResult::failure(RenderStatus::BadRequest, error));
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.size() >= options_.maxQueued) {
        ++failed_;
        return ready(RenderResult::failure(RenderStatus::Overloaded,
                                           "render queue full (" + std::to_string(queue_.size()) + " waiting)"));
    }
    Job job{std::move(request), {}, Clock::now()};
    std::future<RenderResult> future = job.promise.get_future();
    queue_.push_back(std::move(job));
    wake_.notify_one();
    return future;
}

RendererStats PoolRenderer::stats() const {
    RendererStats s;
    s.contexts = contexts_;
    s.rendered = rendered_;
    s.failed = failed_;
    s.textureUploads = uploads_;
    std::lock_guard<std::mutex> lock(mutex_);
    s.queued = queue_.size();
    return s;
}

}  // namespace

std::unique_ptr<Renderer> detail::createPoolRenderer(const RendererOptions& options) {
    return std::make_unique<PoolRenderer>(options);
}

}  // namespace probe::render
