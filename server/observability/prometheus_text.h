#ifndef LOCUS_SERVER_OBSERVABILITY_PROMETHEUS_TEXT_H_
#define LOCUS_SERVER_OBSERVABILITY_PROMETHEUS_TEXT_H_

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/string_view.h"

namespace locus::server::observability {

// Content-Type of the text exposition format PrometheusText writes.
inline constexpr char kPrometheusContentType[] = "text/plain; version=0.0.4; charset=utf-8";

using Labels = std::vector<std::pair<std::string, std::string>>;

// Writes metrics in Prometheus's text exposition format (0.0.4): each
// family's HELP and TYPE lines, then its samples. Label values are escaped;
// names must already be valid ([a-zA-Z_:][a-zA-Z0-9_:]*).
class PrometheusText {
 public:
  // Starts a family: `type` is counter, gauge or histogram.
  void Family(absl::string_view name, absl::string_view type, absl::string_view help);
  // name{label="value",...} value
  void Sample(absl::string_view name, const Labels& labels, double value);
  // A histogram's samples: name_bucket{...,le="bound"} (cumulative counts;
  // `bucket_counts` has one more entry than `bounds`, the +Inf bucket),
  // name_sum and name_count.
  void Histogram(absl::string_view name, const Labels& labels, const std::vector<double>& bounds,
                 const std::vector<uint64_t>& bucket_counts, double sum);

  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

}  // namespace locus::server::observability

#endif  // LOCUS_SERVER_OBSERVABILITY_PROMETHEUS_TEXT_H_
