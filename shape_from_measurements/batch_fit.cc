#include "shape_from_measurements/batch_fit.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/error.h"

namespace d3p {
namespace {

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = p / 100 * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos)), hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

}  // namespace

std::vector<SubjectFit> FitSubjects(const BodyModel& model, const BodyMeasurer& measurer,
                                    const std::vector<std::pair<std::string, TapeSheet>>& subjects,
                                    const ShapePrior& prior, const ShapeFitOptions& options,
                                    int threads, const std::function<void()>& progress) {
  std::vector<SubjectFit> out(subjects.size());
  std::atomic<size_t> next{0};
  std::mutex mutex;
  std::exception_ptr error;
  auto work = [&] {
    for (;;) {
      const size_t i = next++;
      if (i >= subjects.size()) return;
      try {
        ShapeFitOptions o = options;
        o.seed = options.seed + static_cast<unsigned>(i);
        out[i] = {subjects[i].first, FitShape(model, measurer, subjects[i].second, prior, o)};
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        next = subjects.size();
        return;
      }
      if (progress) {
        std::lock_guard lock(mutex);
        progress();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, threads); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return out;
}

std::string AccuracyReport(const std::vector<SubjectFit>& men, const std::vector<SubjectFit>& women,
                           const std::string& how) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1);
  auto signed_residuals = [](const std::vector<SubjectFit>& fits, int m) {
    std::vector<double> r;
    for (const auto& f : fits) {
      if (f.fit.targets.mm[m]) r.push_back(f.fit.fitted[m] - *f.fit.targets.mm[m]);
    }
    return r;
  };
  auto residuals = [&](const std::vector<SubjectFit>& fits, int m) {
    std::vector<double> r = signed_residuals(fits, m);
    for (double& x : r) x = std::abs(x);
    return r;
  };
  std::vector<SubjectFit> all = men;
  all.insert(all.end(), women.begin(), women.end());
  s << how << "\n\n";
  s << "Absolute residuals, and in the last column the mean signed residual (fitted − measured), "
       "which shows what the model misses systematically.\n\n";
  s << "| measurement | men: mean | men: 95th pct | women: mean | women: 95th pct | all: mean | "
       "all: 95th pct | all: mean signed |\n";
  s << "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (int m = 0; m < kNumMeasurements; ++m) {
    const auto a = residuals(men, m), b = residuals(women, m), c = residuals(all, m);
    s << "| " << Measurements()[m].name << " | " << Mean(a) << " | " << Percentile(a, 95) << " | "
      << Mean(b) << " | " << Percentile(b, 95) << " | " << Mean(c) << " | " << Percentile(c, 95)
      << " | " << std::showpos << Mean(signed_residuals(all, m)) << std::noshowpos << " |\n";
  }
  s << "\nPer-subject mean absolute residual (mm), over the subject's measurements:\n\n";
  s << "| group | subjects | 5th pct | 25th pct | median | 75th pct | 95th pct | max | mean fit "
       "time (s) |\n";
  s << "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& [name, fits] :
       {std::pair<const char*, const std::vector<SubjectFit>*>{"men", &men},
        {"women", &women},
        {"all", &all}}) {
    std::vector<double> per, seconds;
    for (const auto& f : *fits) {
      per.push_back(f.fit.mean_abs_residual_mm);
      seconds.push_back(f.fit.seconds);
    }
    s << "| " << name << " | " << per.size() << " | " << Percentile(per, 5) << " | "
      << Percentile(per, 25) << " | " << Percentile(per, 50) << " | " << Percentile(per, 75)
      << " | " << Percentile(per, 95) << " | " << Percentile(per, 100) << " | "
      << std::setprecision(2) << Mean(seconds) << std::setprecision(1) << " |\n";
  }
  return s.str();
}

}  // namespace d3p
