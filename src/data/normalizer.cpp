#include "data/normalizer.h"

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace lookat::data {
namespace {
constexpr double kConstant = 1e-9;  // a range below this is a constant dimension
}

Normalizer Normalizer::fit(const Eigen::MatrixXd& rows) {
  if (rows.rows() == 0) throw std::invalid_argument("cannot fit a normaliser on no data");
  Normalizer n;
  n.lower_ = rows.colwise().minCoeff().transpose();
  n.upper_ = rows.colwise().maxCoeff().transpose();
  return n;
}

Eigen::VectorXd Normalizer::scale() const {
  Eigen::VectorXd s(dim());
  for (int i = 0; i < dim(); ++i) {
    const double range = upper_[i] - lower_[i];
    s[i] = range > kConstant ? 2.0 / range : 1.0;
  }
  return s;
}

Eigen::VectorXd Normalizer::offset() const {
  Eigen::VectorXd o(dim());
  const Eigen::VectorXd s = scale();
  for (int i = 0; i < dim(); ++i) {
    const double range = upper_[i] - lower_[i];
    o[i] = range > kConstant ? -1.0 - s[i] * lower_[i] : -lower_[i];
  }
  return o;
}

Eigen::VectorXd Normalizer::normalize(const Eigen::VectorXd& x) const {
  return scale().cwiseProduct(x) + offset();
}

Eigen::VectorXd Normalizer::unnormalize(const Eigen::VectorXd& y) const {
  return (y - offset()).cwiseQuotient(scale());
}

std::string Normalizer::to_json() const {
  return nlohmann::json{{"lower", std::vector<double>(lower_.data(), lower_.data() + lower_.size())},
                        {"upper", std::vector<double>(upper_.data(), upper_.data() + upper_.size())}}
      .dump();
}

Normalizer Normalizer::from_json(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  const auto lower = j.at("lower").get<std::vector<double>>();
  const auto upper = j.at("upper").get<std::vector<double>>();
  if (lower.size() != upper.size()) throw std::invalid_argument("normaliser bounds of different lengths");
  Normalizer n;
  n.lower_ = Eigen::Map<const Eigen::VectorXd>(lower.data(), lower.size());
  n.upper_ = Eigen::Map<const Eigen::VectorXd>(upper.data(), upper.size());
  return n;
}

}  // namespace lookat::data
