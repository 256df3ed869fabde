#include "service/metrics.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace probe::server {
namespace {

std::string formatValue(double v) {
    if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
    if (std::isnan(v)) return "NaN";
    if (v == std::floor(v) && std::fabs(v) < 1e15) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.0f", v);
        return buf;
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

std::string escapeLabel(const std::string& v) {
    std::string out;
    for (char c : v) {
        if (c == '\\' || c == '"') out += '\\';
        if (c == '\n') {
            out += "\\n";
            continue;
        }
        out += c;
    }
    return out;
}

std::string labelText(const Labels& labels, const std::string& extraKey = "",
                      const std::string& extraValue = "") {
    if (labels.empty() && extraKey.empty()) return "";
    std::string out = "{";
    bool first = true;
    for (const auto& [k, v] : labels) {
        out += (first ? "" : ",") + k + "=\"" + escapeLabel(v) + "\"";
        first = false;
    }
    if (!extraKey.empty()) out += (first ? "" : ",") + extraKey + "=\"" + extraValue + "\"";
    return out + "}";
}

const char* typeName(MetricType t) {
    switch (t) {
        case MetricType::Counter: return "counter";
        case MetricType::Gauge: return "gauge";
        case MetricType::Histogram: return "histogram";
    }
    return "untyped";
}

const std::vector<double> kLatencyBuckets = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                             0.1,    0.25,  0.5,    1.0,   2.5,  5.0,   10.0};

}  // namespace

Metrics::Metrics() {
    describe("probe_http_requests_total", MetricType::Counter,
             "HTTP requests answered, by route, method and status.");
    describe("probe_http_request_duration_seconds", MetricType::Histogram,
             "Time from the request line read to the response written, by route.",
             kLatencyBuckets);
    describe("probe_http_refused_total", MetricType::Counter,
             "Requests refused while being received, by reason (request_line_too_long: 414, "
             "header_too_large: 431, timeout: 408, body_too_large: 413, malformed: 400, "
             "unsupported_coding: 501, http_version: 505, body_budget, max_connections, "
             "max_connections_per_ip, shutting_down: 503).");
    describe("probe_computations_total", MetricType::Counter,
             "Probe analyses run (decode, projection, derived forms), by outcome.");
    describe("probe_coalesced_requests_total", MetricType::Counter,
             "Requests that waited for an identical computation already running.");
    describe("probe_rejected_total", MetricType::Counter,
             "Computations refused because the work queue was full (HTTP 429).");
    describe("probe_uploads_unstored_total", MetricType::Counter,
             "Uploads answered without being stored (200, stored: false): the store refused "
             "their image or record.");
    describe("probe_deadline_exceeded_total", MetricType::Counter,
             "Computations past --deadline-s (HTTP 504, nothing cached).");
    describe("probe_decode_seconds", MetricType::Histogram, "Image decode time per computation.",
             kLatencyBuckets);
    describe("probe_projection_seconds", MetricType::Histogram,
             "SH projection time per computation.", kLatencyBuckets);
    describe("probe_computation_seconds", MetricType::Histogram,
             "Whole computation time, decode to serialised document.", kLatencyBuckets);
    describe("probe_result_lookups_total", MetricType::Counter,
             "Result lookups by where the result came from (memory, disk, computed).");
}

void Metrics::describe(const std::string& name, MetricType type, std::string help,
                       std::vector<double> buckets) {
    order_.push_back(name);
    families_[name] = Family{type, std::move(help), std::move(buckets), {}, {}};
}

void Metrics::inc(const std::string& name, const Labels& labels, double by) {
    std::lock_guard lock(mutex_);
    auto it = families_.find(name);
    if (it != families_.end()) it->second.counters[labels] += by;
}

double Metrics::counter(const std::string& name, const Labels& labels) const {
    std::lock_guard lock(mutex_);
    auto it = families_.find(name);
    if (it == families_.end()) return 0.0;
    auto c = it->second.counters.find(labels);
    return c == it->second.counters.end() ? 0.0 : c->second;
}

void Metrics::observe(const std::string& name, const Labels& labels, double value) {
    std::lock_guard lock(mutex_);
    auto it = families_.find(name);
    if (it == families_.end()) return;
    Family& f = it->second;
    Histogram& h = f.histograms[labels];
    if (h.counts.empty()) h.counts.assign(f.buckets.size(), 0);
    for (std::size_t i = 0; i < f.buckets.size(); ++i) {
        if (value <= f.buckets[i]) {
            ++h.counts[i];
            break;
        }
    }
    h.sum += value;
    ++h.count;
}

std::string Metrics::render(const std::vector<Sample>& sampled) const {
    std::ostringstream out;
    {
        std::lock_guard lock(mutex_);
        for (const auto& name : order_) {
            const Family& f = families_.at(name);
            out << "# HELP " << name << " " << f.help << "\n# TYPE " << name << " "
                << typeName(f.type) << "\n";
            if (f.type != MetricType::Histogram) {
                for (const auto& [labels, v] : f.counters)
                    out << name << labelText(labels) << " " << formatValue(v) << "\n";
                continue;
            }
            for (const auto& [labels, h] : f.histograms) {
                std::uint64_t cumulative = 0;
                for (std::size_t i = 0; i < f.buckets.size(); ++i) {
                    cumulative += h.counts[i];
                    out << name << "_bucket" << labelText(labels, "le", formatValue(f.buckets[i]))
                        << " " << cumulative << "\n";
                }
                out << name << "_bucket" << labelText(labels, "le", "+Inf") << " " << h.count
                    << "\n";
                out << name << "_sum" << labelText(labels) << " " << formatValue(h.sum) << "\n";
                out << name << "_count" << labelText(labels) << " " << h.count << "\n";
            }
        }
    }
    std::vector<std::string> seen;
    for (std::size_t i = 0; i < sampled.size(); ++i) {
        const Sample& s = sampled[i];
        bool done = false;
        for (const auto& n : seen) done = done || n == s.name;
        if (done) continue;
        seen.push_back(s.name);
        out << "# HELP " << s.name << " " << s.help << "\n# TYPE " << s.name << " "
            << typeName(s.type) << "\n";
        for (std::size_t j = i; j < sampled.size(); ++j)
            if (sampled[j].name == s.name)
                out << s.name << labelText(sampled[j].labels) << " "
                    << formatValue(sampled[j].value) << "\n";
    }
    return out.str();
}

}  // namespace probe::server
