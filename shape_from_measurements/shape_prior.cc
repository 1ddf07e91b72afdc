#include "shape_from_measurements/shape_prior.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <random>

#include "body/body_evaluator.h"
#include "body/body_model.h"
#include "body/model_location.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/json_fields.h"
#include "core/logging.h"

namespace d3p {
namespace {

double LogSumExp(const std::vector<double>& a) {
  double m = -INFINITY;
  for (double x : a) m = std::max(m, x);
  if (!std::isfinite(m)) return m;
  double s = 0;
  for (double x : a) s += std::exp(x - m);
  return m + std::log(s);
}

}  // namespace

ShapePrior ShapePrior::StandardNormal(int dimensions) {
  ShapePrior p;
  p.weights_ = {1.0};
  p.means_ = {Eigen::VectorXd::Zero(dimensions)};
  p.covariances_ = {Eigen::MatrixXd::Identity(dimensions, dimensions)};
  p.provenance = "standard normal (no prior learned)";
  p.Prepare();
  return p;
}

void ShapePrior::Prepare() {
  factors_.clear();
  inverse_factors_.clear();
  log_normalisers_.clear();
  log_p_max_ = -INFINITY;
  for (size_t k = 0; k < weights_.size(); ++k) {
    const Eigen::LLT<Eigen::MatrixXd> llt(covariances_[k]);
    D3P_REQUIRE(llt.info() == Eigen::Success)
        << "shape prior: covariance " << k << " is not positive definite";
    const Eigen::MatrixXd l = llt.matrixL();
    inverse_factors_.push_back(
        l.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(l.rows(), l.cols())));
    factors_.push_back(l);
    const double log_det = 2 * l.diagonal().array().log().sum();
    log_normalisers_.push_back(std::log(weights_[k]) -
                               0.5 * (log_det + l.rows() * std::log(2 * M_PI)));
    log_p_max_ = std::max(log_p_max_, log_normalisers_.back());
  }
}

double ShapePrior::LogComponent(int k, const Eigen::VectorXd& z) const {
  const Eigen::VectorXd y = inverse_factors_[k].triangularView<Eigen::Lower>() * (z - means_[k]);
  return log_normalisers_[k] - 0.5 * y.squaredNorm();
}

int ShapePrior::MostResponsibleComponent(const Eigen::VectorXd& z) const {
  int best = 0;
  for (int k = 1; k < components(); ++k) {
    if (LogComponent(k, z) > LogComponent(best, z)) best = k;
  }
  return best;
}

Eigen::VectorXd ShapePrior::Sample(std::mt19937& rng) const {
  std::discrete_distribution<int> pick(weights_.begin(), weights_.end());
  const int k = pick(rng);
  std::normal_distribution<double> n(0, 1);
  Eigen::VectorXd u(dimensions());
  for (int i = 0; i < u.size(); ++i) u[i] = n(rng);
  return means_[k] + factors_[k].triangularView<Eigen::Lower>() * u;
}

double ShapePrior::Energy(const Eigen::VectorXd& z) const {
  std::vector<double> terms(weights_.size());
  for (int k = 0; k < components(); ++k) terms[k] = LogComponent(k, z);
  return log_p_max_ - LogSumExp(terms);
}

ShapePrior ShapePrior::Fit(const std::vector<Eigen::VectorXd>& samples, int components,
                           unsigned seed, int max_iterations, double regularization) {
  const int n = static_cast<int>(samples.size());
  D3P_REQUIRE(n > components && components >= 1)
      << "shape prior: " << n << " samples for " << components << " components";
  const int d = static_cast<int>(samples[0].size());
  std::mt19937_64 rng(seed);
  // k-means++ seeding of the means.
  ShapePrior p;
  p.means_.push_back(samples[std::uniform_int_distribution<int>(0, n - 1)(rng)]);
  std::vector<double> d2(n);
  while (static_cast<int>(p.means_.size()) < components) {
    for (int i = 0; i < n; ++i) {
      d2[i] = 1e300;
      for (const auto& m : p.means_) d2[i] = std::min(d2[i], (samples[i] - m).squaredNorm());
    }
    p.means_.push_back(samples[std::discrete_distribution<int>(d2.begin(), d2.end())(rng)]);
  }
  Eigen::MatrixXd pooled = Eigen::MatrixXd::Zero(d, d);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d);
  for (const auto& s : samples) mean += s / n;
  for (const auto& s : samples) pooled += (s - mean) * (s - mean).transpose() / n;
  p.weights_.assign(components, 1.0 / components);
  p.covariances_.assign(components, pooled + regularization * Eigen::MatrixXd::Identity(d, d));
  p.Prepare();
  // EM.
  Eigen::MatrixXd resp(n, components);
  double previous = -INFINITY;
  std::vector<double> terms(components);
  for (int it = 0; it < max_iterations; ++it) {
    double total = 0;
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < components; ++k) terms[k] = p.LogComponent(k, samples[i]);
      const double lse = LogSumExp(terms);
      total += lse;
      for (int k = 0; k < components; ++k) resp(i, k) = std::exp(terms[k] - lse);
    }
    p.log_likelihood_ = total / n;
    for (int k = 0; k < components; ++k) {
      const double nk = std::max(resp.col(k).sum(), 1e-9);
      Eigen::VectorXd mk = Eigen::VectorXd::Zero(d);
      for (int i = 0; i < n; ++i) mk += resp(i, k) * samples[i];
      mk /= nk;
      Eigen::MatrixXd ck = regularization * Eigen::MatrixXd::Identity(d, d);
      for (int i = 0; i < n; ++i)
        ck += resp(i, k) / nk * (samples[i] - mk) * (samples[i] - mk).transpose();
      p.weights_[k] = nk / n;
      p.means_[k] = mk;
      p.covariances_[k] = ck;
    }
    p.Prepare();
    if (std::abs(p.log_likelihood_ - previous) < 1e-7 * std::abs(p.log_likelihood_)) break;
    previous = p.log_likelihood_;
  }
  return p;
}

void ShapePrior::Write(const std::filesystem::path& path) const {
  nlohmann::json j;
  j["format"] = "d3p.shape_prior";
  j["version"] = 1;
  j["coordinates"] = "z = (alpha / sigma_alpha, beta / sigma_beta), sigmas from the body model";
  j["provenance"] = provenance;
  j["mean_log_likelihood"] = log_likelihood_;
  nlohmann::json comps = nlohmann::json::array();
  for (int k = 0; k < components(); ++k) {
    std::vector<std::vector<double>> cov(dimensions(), std::vector<double>(dimensions()));
    for (int r = 0; r < dimensions(); ++r) {
      for (int c = 0; c < dimensions(); ++c) cov[r][c] = covariances_[k](r, c);
    }
    comps.push_back(
        {{"weight", weights_[k]},
         {"mean", std::vector<double>(means_[k].data(), means_[k].data() + dimensions())},
         {"covariance", cov}});
  }
  j["components"] = comps;
  WriteFileAtomic(path, j.dump(1) + "\n");
}

ShapePrior ShapePrior::Read(const std::filesystem::path& path) {
  const std::string source = path.string();
  const nlohmann::json j = ParseJsonText(ReadTextFile(path), source);
  if (!j.is_object() || !j.contains("format") || j["format"] != "d3p.shape_prior")
    ThrowInputError(source, "format", "expected \"d3p.shape_prior\"");
  if (!j.contains("components") || !j["components"].is_array() || j["components"].empty()) {
    ThrowInputError(source, "components", "expected a non-empty array");
  }
  ShapePrior p;
  try {
    p.provenance = j.value("provenance", "");
    p.log_likelihood_ = j.value("mean_log_likelihood", 0.0);
  } catch (const nlohmann::json::exception&) {
    ThrowInputError(source, "provenance, mean_log_likelihood", "expected a string and a number");
  }
  int d = -1;
  double total = 0;
  for (size_t k = 0; k < j["components"].size(); ++k) {
    const auto& c = j["components"][k];
    const std::string field = "components[" + std::to_string(k) + "]";
    try {
      const std::vector<double> mean = c.at("mean").get<std::vector<double>>();
      const auto cov = c.at("covariance").get<std::vector<std::vector<double>>>();
      const double w = c.at("weight").get<double>();
      if (d < 0) d = static_cast<int>(mean.size());
      if (static_cast<int>(mean.size()) != d || static_cast<int>(cov.size()) != d)
        ThrowInputError(source, field, "inconsistent sizes");
      if (!(w > 0) || !std::isfinite(w))
        ThrowInputError(source, field + ".weight", "must be positive", FormatDouble(w));
      Eigen::MatrixXd m(d, d);
      for (int r = 0; r < d; ++r) {
        if (static_cast<int>(cov[r].size()) != d)
          ThrowInputError(source, field + ".covariance", "not square");
        for (int col = 0; col < d; ++col) m(r, col) = cov[r][col];
      }
      if (Eigen::LLT<Eigen::MatrixXd>(m).info() != Eigen::Success)
        ThrowInputError(source, field + ".covariance", "not positive definite");
      p.weights_.push_back(w);
      p.means_.push_back(Eigen::Map<const Eigen::VectorXd>(mean.data(), d));
      p.covariances_.push_back(m);
      total += w;
    } catch (const nlohmann::json::exception& e) {
      ThrowInputError(source, field, std::string("bad component: ") + e.what());
    }
  }
  if (std::abs(total - 1) > 1e-6)
    ThrowInputError(source, "components", "weights must sum to 1", FormatDouble(total));
  p.Prepare();
  return p;
}

std::filesystem::path DefaultShapePriorPath() {
  if (const char* env = std::getenv("D3P_SHAPE_PRIOR"); env && *env) return env;
  return InstalledSharePath("shape_prior.json");
}

ShapePrior LoadShapePrior(const std::filesystem::path& path) {
  const std::filesystem::path p = path.empty() ? DefaultShapePriorPath() : path;
  if (!path.empty() || std::filesystem::exists(p)) {
    ShapePrior prior = ShapePrior::Read(p);
    constexpr int kShapeCoordinates = kNumBoneScales + kNumShapeOffsets;
    if (prior.dimensions() != kShapeCoordinates) {
      ThrowInputError(p.string(), "components[0].mean",
                      "expected " + std::to_string(kShapeCoordinates) +
                          " standardised shape coordinates (alpha, beta)",
                      std::to_string(prior.dimensions()));
    }
    return prior;
  }
  D3P_LOG(kWarning) << "no shape prior at " << p
                    << "; using a standard normal (run d3p shape learn-prior)";
  return ShapePrior::StandardNormal(kNumBoneScales + kNumShapeOffsets);
}

}  // namespace d3p
