#pragma once

// The shape prior: a Gaussian mixture over the 34 standardised shape
// coordinates z = (α/σ_α, β/σ_β), σ from the body model's parameter tables.
// E_prior(z) = −log p(z) + log p_max, where p_max is the largest density of a
// component at its own mean, so E_prior is about 0 at the most likely shapes
// and grows as ½·(Mahalanobis distance)² away from them.

#include <Eigen/Core>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace d3p {

class ShapePrior {
 public:
  // One standard normal component: the prior before one is learned.
  static ShapePrior StandardNormal(int dimensions);
  // EM on `samples` (k-means++ seeding from `seed`); `regularization` is added
  // to each covariance's diagonal (standardised units²).
  static ShapePrior Fit(const std::vector<Eigen::VectorXd>& samples, int components, unsigned seed,
                        int max_iterations = 200, double regularization = 1e-3);

  double Energy(const Eigen::VectorXd& z) const;  // E_prior
  int dimensions() const { return means_.empty() ? 0 : static_cast<int>(means_[0].size()); }
  int components() const { return static_cast<int>(weights_.size()); }
  const std::vector<double>& weights() const { return weights_; }
  const std::vector<Eigen::VectorXd>& means() const { return means_; }
  const std::vector<Eigen::MatrixXd>& covariances() const { return covariances_; }
  double log_likelihood() const { return log_likelihood_; }
  // One draw: a component by weight, then its Gaussian.
  Eigen::VectorXd Sample(std::mt19937& rng) const;
  // The component with the largest weighted density at z.
  int MostResponsibleComponent(const Eigen::VectorXd& z) const;
  // L⁻¹ with Σ_k = L Lᵀ: component k's Mahalanobis residual is L⁻¹(z − μ_k).
  const Eigen::MatrixXd& inverse_factor(int k) const {
    return inverse_factors_[k];
  }  // of the samples it was fitted to (mean per sample)

  std::string provenance;  // how it was made (command, data, seed)

  // JSON (docs/formats.md); reading checks sizes, weights and positive-definite covariances, and
  // names the file.
  void Write(const std::filesystem::path& path) const;
  static ShapePrior Read(const std::filesystem::path& path);

 private:
  void Prepare();  // Cholesky factors and log normalisers
  double LogComponent(int k, const Eigen::VectorXd& z) const;

  std::vector<double> weights_;
  std::vector<Eigen::VectorXd> means_;
  std::vector<Eigen::MatrixXd> covariances_;
  std::vector<Eigen::MatrixXd> factors_;          // L with Σ = L Lᵀ
  std::vector<Eigen::MatrixXd> inverse_factors_;  // L⁻¹
  std::vector<double> log_normalisers_;           // log(w_k) − ½ log|2πΣ_k|
  double log_p_max_ = 0;
  double log_likelihood_ = 0;
};

// The learned prior d3p uses by default: $D3P_SHAPE_PRIOR, else
// share/d3p/shape_prior.json beside the binary (the build installs the
// committed data/shape_prior.json there).
std::filesystem::path DefaultShapePriorPath();
// Reads `path`; an empty path reads DefaultShapePriorPath(), and where that
// file does not exist gives a standard normal over α and β (with a warning).
ShapePrior LoadShapePrior(const std::filesystem::path& path = {});

}  // namespace d3p
