// Prometheus text exposition (format 0.0.4) for the service: counters and histograms kept
// here, plus values sampled at scrape time (cache sizes, queue depth) passed to render().
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace probe::server {

using Labels = std::vector<std::pair<std::string, std::string>>;

enum class MetricType { Counter, Gauge, Histogram };

// A value read at scrape time (a counter or a gauge).
struct Sample {
    std::string name;
    MetricType type;
    std::string help;
    Labels labels;
    double value;
};

class Metrics {
public:
    Metrics();

    void inc(const std::string& name, const Labels& labels = {}, double by = 1.0);
    void observe(const std::string& name, const Labels& labels, double value);
    double counter(const std::string& name, const Labels& labels = {}) const;

    // Every described metric, then the samples (grouped by name, in order of first appearance).
    std::string render(const std::vector<Sample>& sampled) const;

private:
    struct Histogram {
        std::vector<std::uint64_t> counts;  // per bucket, not cumulative
        double sum = 0.0;
        std::uint64_t count = 0;
    };
    struct Family {
        MetricType type;
        std::string help;
        std::vector<double> buckets;  // histograms: upper bounds, ascending
        std::map<Labels, double> counters;
        std::map<Labels, Histogram> histograms;
    };
    void describe(const std::string& name, MetricType type, std::string help,
                  std::vector<double> buckets = {});

    mutable std::mutex mutex_;
    std::vector<std::string> order_;
    std::map<std::string, Family> families_;
};


}  // namespace probe::server
