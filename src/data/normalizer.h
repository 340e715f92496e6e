// Min-max normalisation of each dimension to [-1, 1], fitted on the training
// data of the chosen space. A constant dimension maps to 0 and back.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace lookat::data {

class Normalizer {
 public:
  Normalizer() = default;
  /// \brief Fits on rows (one sample per row).
  static Normalizer fit(const Eigen::MatrixXd& rows);
  Eigen::VectorXd normalize(const Eigen::VectorXd& x) const;
  Eigen::VectorXd unnormalize(const Eigen::VectorXd& y) const;
  int dim() const { return static_cast<int>(lower_.size()); }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  /// Scale and offset with y = scale * x + offset (for tensor code).
  Eigen::VectorXd scale() const;
  Eigen::VectorXd offset() const;
  std::string to_json() const;
  static Normalizer from_json(const std::string& text);

 private:
  Eigen::VectorXd lower_, upper_;
};

}  // namespace lookat::data
