// The benchmark's figures and the three ways it shows them: a terminal table, JSON, and charts
// drawn by gnuplot.
#pragma once

#include <string>
#include <vector>

namespace bench {

struct Spread {
  double median = 0, min = 0, max = 0;  // clicks per second over the measured batches
};

struct Breakdown {
  double sort = 0, trace = 0, unsort = 0;  // shares of one batch's wall-clock time (rp_stats)
};

struct Row {
  std::string scene, distribution;
  size_t primitives = 0;
  Spread raypick, raypick_one_thread, naive;
  Breakdown breakdown;
  double brute_force = 0;  // clicks per second on a sample; 0 where not measured
  bool scaling = false;    // part of the sphere scaling series
};

struct SceneInfo {
  std::string name;
  size_t primitives = 0;
  double commit_ms = 0, bytes_per_primitive = 0;
};

struct Latency {
  std::string scene;
  double single_median_us = 0, single_p99_us = 0;    // rp_pick, count 1
  double batch64_median_us = 0, batch64_p99_us = 0;  // rp_pick, count 64
  double naive_median_us = 0, naive_p99_us = 0;      // ray setup + one rtcIntersect1
};

// A figure with the baseline it is read against (measured in the same run).
struct Figure {
  std::string name;
  double value = 0;
  std::string unit;
  std::string baseline_name;  // empty: no baseline
  double baseline = 0;
};

struct Report {
  bool quick = false;
  std::string cpu;  // the CPU's model name: ratios differ from one CPU to another
  std::string isa;  // the instruction-set path Embree traces with
  unsigned threads = 0;
  size_t clicks_per_batch = 0;
  int batches = 0;
  std::vector<Row> rows;
  std::vector<SceneInfo> scenes;
  std::vector<Latency> latencies;
  std::vector<Figure> figures;  // scenes in motion, instancing memory, glTF loading
  double allocations_per_warm_batch = 0;
  double peak_rss_mib = 0;
};

void print_table(const Report& report);
void write_json(const Report& report, const std::string& path);
// Writes throughput.png and scaling.png into dir; returns false (with a note) if gnuplot is missing.
bool draw_charts(const Report& report, const std::string& dir);

}  // namespace bench
