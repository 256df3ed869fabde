#include "probe/render/probe_preview.h"

#include <algorithm>

namespace probe::render {

std::string backgroundKey(std::string_view probeId, Frame frame) {
    return std::string(probeId) + "/" + std::string(frameName(frame));
}

PreviewRequest makePreviewRequest(const ProbeResult& probe, const PreviewParams& params,
                                  std::shared_ptr<const Image> environment, std::string key) {
    PreviewRequest request;
    request.matrices = probe.matrices;
    request.size = params.size;
    request.exposureEv = params.exposureEv;
    request.tonemap = params.tonemap;
    request.background = params.background;
    if (params.background) {
        request.backgroundEquirect = std::move(environment);
        request.backgroundKey = std::move(key);
    }
    return request;
}

std::shared_ptr<const Image> EnvironmentCache::get(const std::string& key, const std::function<Image()>& make) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto found = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.key == key; });
        if (found != entries_.end()) {
            entries_.splice(entries_.begin(), entries_, found);
            return entries_.front().image;
        }
    }
    auto image = std::make_shared<const Image>(make());
    std::lock_guard<std::mutex> lock(mutex_);
    auto found = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.key == key; });
    if (found != entries_.end()) return found->image;  // another thread made it meanwhile
    entries_.push_front(Entry{key, image});
    if (entries_.size() > capacity_) entries_.pop_back();
    return image;
}

std::size_t EnvironmentCache::size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return entries_.size();
}

}  // namespace probe::render
