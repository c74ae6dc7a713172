#pragma once

#include <Eigen/Dense>
#include <complex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace maglev::design_tool {

/// A request that cannot be answered as asked (missing key, wrong shape, unknown method). The
/// tool reports it as {"error": message} like the solvers' own failures; a separate type so the
/// messages can name the JSON key.
struct RequestError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Matrix `key` of `request`: an array of rows of numbers (all rows equally long; [] is 0×0).
Eigen::MatrixXd matrix_at(const nlohmann::json& request, const std::string& key);
/// Poles `key`: an array whose items are numbers (real) or [re, im] pairs.
std::vector<std::complex<double>> poles_at(const nlohmann::json& request, const std::string& key);
/// A finite number `key`.
double number_at(const nlohmann::json& request, const std::string& key);

nlohmann::json to_json(const Eigen::MatrixXd& m);
/// Complex values as [re, im] pairs.
nlohmann::json to_json(const Eigen::VectorXcd& v);

/// One JSON operation of `maglev-design <op>`: care, place, c2d or hinf (see README.md for the
/// keys). Throws RequestError for malformed requests, std::invalid_argument/std::domain_error
/// from the solvers; the caller turns both into {"error": …}.
nlohmann::json run_operation(std::string_view op, const nlohmann::json& request);

/// The operations run_operation knows, for --help.
inline constexpr std::string_view kOperations[] = {"care", "place", "c2d", "hinf"};

}  // namespace maglev::design_tool
