#include "report.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace bench {

namespace {

double ratio(double a, double b) { return b > 0 ? a / b : 0; }

// A figure as printed with `decimals` digits after the point: no "-0.00" for a zero.
double shown(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  const double rounded = std::round(value * scale) / scale;
  return rounded == 0 ? 0.0 : rounded;
}

// "x1.234" where both figures, as printed, are finite and not zero; "n/a" otherwise (two times
// that both print as 0.00 ms have no ratio worth reading).
std::string ratio_text(double value, double baseline, int decimals, const char* format = "x%.3f") {
  const double a = shown(value, decimals), b = shown(baseline, decimals);
  if (!std::isfinite(a) || !std::isfinite(b) || a == 0 || b == 0) return "n/a";
  char text[64];
  std::snprintf(text, sizeof text, format, value / baseline);
  return text;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string json_spread(const Spread& s) {
  char text[160];
  std::snprintf(text, sizeof text, "{\"median\": %.0f, \"min\": %.0f, \"max\": %.0f}", s.median, s.min, s.max);
  return text;
}

}  // namespace

void print_table(const Report& r) {
  std::printf("\nraypick benchmark: %zu clicks per batch, median of %d batches, %u threads%s\n", r.clicks_per_batch,
              r.batches, r.threads, r.quick ? " (quick smoke run: small scenes, figures mean little)" : "");
  std::printf("CPU: %s; Embree path: %s\n", r.cpu.c_str(), r.isa.c_str());
  std::printf(
      "Ratios are against the naive loop (input order, one rtcIntersect1 per click, one thread, over an "
      "Embree scene of its own), measured alternately in this run.\n\n");
  std::printf("%-16s %-10s %9s | %8s %7s %7s %7s | %8s %7s | %8s %6s | %6s %6s %6s\n", "scene", "clicks", "prims",
              "Mclick/s", "min", "max", "ns/clk", "naive", "ratio", "1 thread", "scale", "sort", "trace", "unsort");
  for (const Row& row : r.rows) {
    std::printf("%-16s %-10s %9zu | %8.2f %7.2f %7.2f %7.1f | %8.2f %6.2fx | %8.2f %5.2fx | %5.1f%% %5.1f%% %5.1f%%\n",
                row.scene.c_str(), row.distribution.c_str(), row.primitives, row.raypick.median / 1e6,
                row.raypick.min / 1e6, row.raypick.max / 1e6, 1e9 / row.raypick.median, row.naive.median / 1e6,
                ratio(row.raypick.median, row.naive.median), row.raypick_one_thread.median / 1e6,
                ratio(row.raypick.median, row.raypick_one_thread.median), 100 * row.breakdown.sort,
                100 * row.breakdown.trace, 100 * row.breakdown.unsort);
  }
  bool any_brute = false;
  for (const Row& row : r.rows) any_brute = any_brute || row.brute_force > 0;
  if (any_brute) {
    std::printf("\nSphere scaling: ns per click (uniform clicks)\n%10s | %10s %10s %12s\n", "spheres", "raypick",
                "naive", "brute force");
    for (const Row& row : r.rows)
      if (row.scaling)
        std::printf("%10zu | %10.1f %10.1f %12.1f\n", row.primitives, 1e9 / row.raypick.median, 1e9 / row.naive.median,
                    row.brute_force > 0 ? 1e9 / row.brute_force : 0.0);
  }
  std::printf("\nScenes: %-16s %10s %12s %14s\n", "", "primitives", "commit ms", "bytes/primitive");
  for (const SceneInfo& s : r.scenes)
    std::printf("        %-16s %10zu %12.1f %14.1f\n", s.name.c_str(), s.primitives, s.commit_ms,
                s.bytes_per_primitive);
  std::printf("\nSingle-click latency (microseconds, median / p99):\n");
  for (const Latency& l : r.latencies)
    std::printf(
        "  %-16s rp_pick x1 %6.2f / %6.2f   rp_pick x64 %7.2f / %7.2f   naive x1 %6.2f / %6.2f   "
        "(x1 ratio %s)\n",
        l.scene.c_str(), l.single_median_us, l.single_p99_us, l.batch64_median_us, l.batch64_p99_us, l.naive_median_us,
        l.naive_p99_us, ratio_text(l.single_median_us, l.naive_median_us, 2, "%.2f").c_str());
  if (!r.figures.empty())
    std::printf(
        "\nWorld rays, ids only, click-through, marquees, pick radius, filters, scenes in motion, instancing and "
        "glTF:\n");
  for (const Figure& f : r.figures) {
    std::printf("  %-58s %12.2f %-6s", f.name.c_str(), shown(f.value, 2), f.unit.c_str());
    if (!f.baseline_name.empty())
      std::printf("  vs %-34s %12.2f %-6s (%s)", f.baseline_name.c_str(), shown(f.baseline, 2), f.unit.c_str(),
                  ratio_text(f.value, f.baseline, 2).c_str());
    std::printf("\n");
  }
  std::printf("\nHeap allocations per warm batch: %.1f   Peak RSS: %.0f MiB\n", r.allocations_per_warm_batch,
              r.peak_rss_mib);
}

void write_json(const Report& r, const std::string& path) {
  std::ofstream out(path);
  out << "{\n  \"quick\": " << (r.quick ? "true" : "false") << ",\n  \"cpu\": " << json_string(r.cpu)
      << ",\n  \"isa\": " << json_string(r.isa) << ",\n  \"threads\": " << r.threads
      << ",\n  \"clicks_per_batch\": " << r.clicks_per_batch << ",\n  \"batches\": " << r.batches
      << ",\n  \"baseline\": \"naive loop: input order, one rtcIntersect1 per click, one thread\",\n  \"rows\": [\n";
  for (size_t i = 0; i < r.rows.size(); ++i) {
    const Row& row = r.rows[i];
    char numbers[512];
    std::snprintf(numbers, sizeof numbers,
                  "\"ns_per_click\": %.2f, \"ratio_to_naive\": %.3f, \"thread_scaling\": %.3f, \"brute_force\": %.0f, "
                  "\"breakdown\": {\"sort\": %.4f, \"trace\": %.4f, \"unsort\": %.4f}",
                  1e9 / row.raypick.median, ratio(row.raypick.median, row.naive.median),
                  ratio(row.raypick.median, row.raypick_one_thread.median), row.brute_force, row.breakdown.sort,
                  row.breakdown.trace, row.breakdown.unsort);
    out << "    {\"scene\": " << json_string(row.scene) << ", \"distribution\": " << json_string(row.distribution)
        << ", \"primitives\": " << row.primitives << ", \"scaling_series\": " << (row.scaling ? "true" : "false")
        << ", \"clicks_per_second\": " << json_spread(row.raypick)
        << ", \"one_thread\": " << json_spread(row.raypick_one_thread) << ", \"naive\": " << json_spread(row.naive)
        << ", " << numbers << "}" << (i + 1 < r.rows.size() ? "," : "") << "\n";
  }
  out << "  ],\n  \"scenes\": [\n";
  for (size_t i = 0; i < r.scenes.size(); ++i) {
    const SceneInfo& s = r.scenes[i];
    out << "    {\"name\": " << json_string(s.name) << ", \"primitives\": " << s.primitives
        << ", \"commit_ms\": " << s.commit_ms << ", \"bytes_per_primitive\": " << s.bytes_per_primitive << "}"
        << (i + 1 < r.scenes.size() ? "," : "") << "\n";
  }
  out << "  ],\n  \"latency_us\": [\n";
  for (size_t i = 0; i < r.latencies.size(); ++i) {
    const Latency& l = r.latencies[i];
    out << "    {\"scene\": " << json_string(l.scene) << ", \"single\": {\"median\": " << l.single_median_us
        << ", \"p99\": " << l.single_p99_us << "}, \"batch64\": {\"median\": " << l.batch64_median_us
        << ", \"p99\": " << l.batch64_p99_us << "}, \"naive_single\": {\"median\": " << l.naive_median_us
        << ", \"p99\": " << l.naive_p99_us << "}}" << (i + 1 < r.latencies.size() ? "," : "") << "\n";
  }
  out << "  ],\n  \"figures\": [\n";
  for (size_t i = 0; i < r.figures.size(); ++i) {
    const Figure& f = r.figures[i];
    out << "    {\"name\": " << json_string(f.name) << ", \"value\": " << f.value
        << ", \"unit\": " << json_string(f.unit);
    if (!f.baseline_name.empty())
      out << ", \"baseline\": " << json_string(f.baseline_name) << ", \"baseline_value\": " << f.baseline;
    out << "}" << (i + 1 < r.figures.size() ? "," : "") << "\n";
  }
  out << "  ],\n  \"allocations_per_warm_batch\": " << r.allocations_per_warm_batch
      << ",\n  \"peak_rss_mib\": " << r.peak_rss_mib << "\n}\n";
}

bool draw_charts(const Report& r, const std::string& dir) {
  if (r.rows.empty()) return false;  // a run of other parts (--only) has no scene rows to chart
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    std::fprintf(stderr, "bench: gnuplot not found; charts skipped\n");
    return false;
  }
  {
    std::ofstream data(dir + "/throughput.dat");
    data << "# row raypick one_thread naive (Mclicks/s)\n";
    for (const Row& row : r.rows)
      if (!row.scaling || row.primitives == 100000)
        data << '"' << row.scene << "\\n"
             << row.distribution << "\" " << row.raypick.median / 1e6 << ' ' << row.raypick_one_thread.median / 1e6
             << ' ' << row.naive.median / 1e6 << "\n";
  }
  {
    std::ofstream data(dir + "/scaling.dat");
    data << "# spheres raypick naive brute_force (ns per click)\n";
    for (const Row& row : r.rows)
      if (row.scaling)
        data << row.primitives << ' ' << 1e9 / row.raypick.median << ' ' << 1e9 / row.naive.median << ' '
             << (row.brute_force > 0 ? 1e9 / row.brute_force : 0) << "\n";
  }
  std::ofstream script(dir + "/charts.gnuplot");
  script << "set terminal pngcairo size 1400,700 font 'sans,10'\n"
            "set output '"
         << dir
         << "/throughput.png'\n"
            "set title 'Clicks per second (millions, median; "
         << r.clicks_per_batch << " clicks per batch, " << r.threads
         << " threads)'\n"
            "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.85 border -1\n"
            "set boxwidth 0.9\nset xtics rotate by -35 scale 0 font ',8'\nset grid ytics\n"
            // Beside the plot area, where no bar reaches.
            "set key outside right top vertical Left reverse\n"
            "set ylabel 'million clicks / s'\n"
            "plot '"
         << dir
         << "/throughput.dat' using 2:xtic(1) title 'raypick, all threads', "
            "'' using 3 title 'raypick, 1 thread', '' using 4 title 'naive loop (rtcIntersect1, input order)'\n"
            "set output '"
         << dir
         << "/scaling.png'\n"
            "set title 'Cost per click against scene size (spheres, uniform clicks)'\n"
            "set style data linespoints\nunset xtics\nset xtics auto\nset logscale xy\nset xlabel 'spheres'\n"
            "set ylabel 'ns per click'\nset key inside top left vertical\n"
            "plot '"
         << dir
         << "/scaling.dat' using 1:2 title 'raypick' lw 2, '' using 1:3 title 'naive loop' lw 2, "
            "'' using 1:($4 > 0 ? $4 : 1/0) title 'brute force (tutorial, every sphere)' lw 2\n";
  script.close();
  const std::string command = "gnuplot '" + dir + "/charts.gnuplot'";
  if (std::system(command.c_str()) != 0) {
    std::fprintf(stderr, "bench: gnuplot failed; charts skipped\n");
    return false;
  }
  return true;
}

}  // namespace bench
