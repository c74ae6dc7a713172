#include "tools/design/json_ops.h"

#include <cmath>

#include "core/design/c2d.h"
#include "core/design/care.h"
#include "core/design/hinf.h"
#include "core/design/lti.h"
#include "core/design/place.h"

namespace maglev::design_tool {
namespace {

using nlohmann::json;

const json& require(const json& request, const std::string& key) {
  if (!request.is_object()) throw RequestError("the request must be a JSON object");
  const auto it = request.find(key);
  if (it == request.end()) throw RequestError("missing key '" + key + "'");
  return *it;
}

double finite_number(const json& value, const std::string& what) {
  if (!value.is_number()) throw RequestError(what + ": expected a number, got " + value.dump());
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw RequestError(what + ": must be finite");
  return x;
}

std::string dims(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

/// Shape check with a message naming the key and both shapes, before Eigen could assert.
void expect_shape(const Eigen::MatrixXd& m, const std::string& key, Eigen::Index rows,
                  Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) {
    throw RequestError(key + " must be " + std::to_string(rows) + "x" + std::to_string(cols) +
                       ", got " + dims(m));
  }
}

json care_op(const json& request) {
  const Eigen::MatrixXd A = matrix_at(request, "A");
  const Eigen::MatrixXd B = matrix_at(request, "B");
  const Eigen::MatrixXd Q = matrix_at(request, "Q");
  const Eigen::MatrixXd R = matrix_at(request, "R");
  expect_shape(A, "A", A.rows(), A.rows());
  expect_shape(B, "B", A.rows(), B.cols());
  expect_shape(Q, "Q", A.rows(), A.rows());
  expect_shape(R, "R", B.cols(), B.cols());
  const core::design::CareSolution s = core::design::solve_care(A, B, Q, R);
  return json{{"X", to_json(s.X)},
              {"K", to_json(s.K)},
              {"closed_loop_poles", to_json(s.closed_loop_poles)},
              {"residual", s.residual}};
}

json place_op(const json& request) {
  const Eigen::MatrixXd A = matrix_at(request, "A");
  const Eigen::MatrixXd B = matrix_at(request, "B");
  const auto poles = poles_at(request, "poles");
  expect_shape(A, "A", A.rows(), A.rows());
  expect_shape(B, "B", A.rows(), B.cols());
  if (static_cast<Eigen::Index>(poles.size()) != A.rows()) {
    throw RequestError("poles: need " + std::to_string(A.rows()) + " (one per state), got " +
                       std::to_string(poles.size()));
  }
  const core::design::PlaceResult r = core::design::place(A, B, poles);
  return json{{"K", to_json(r.K)},
              {"closed_loop_poles", to_json(r.closed_loop_poles)},
              {"eigenvector_condition", r.eigenvector_condition}};
}

json c2d_op(const json& request) {
  const core::design::StateSpace sys(matrix_at(request, "A"), matrix_at(request, "B"),
                                     matrix_at(request, "C"), matrix_at(request, "D"));
  const double ts = number_at(request, "Ts");
  const json& method_json = require(request, "method");
  if (!method_json.is_string()) throw RequestError("method: expected \"zoh\" or \"tustin\"");
  const std::string method = method_json.get<std::string>();
  const bool has_prewarp = request.contains("prewarp_rad_s");
  core::design::DiscreteStateSpace d = [&] {
    if (method == "zoh") {
      if (has_prewarp) throw RequestError("prewarp_rad_s: only with method tustin");
      return core::design::c2d_zoh(sys, ts);
    }
    if (method == "tustin") {
      const double w = has_prewarp ? number_at(request, "prewarp_rad_s") : 0.0;
      return core::design::c2d_tustin(sys, ts, w);
    }
    throw RequestError("method: expected \"zoh\" or \"tustin\", got \"" + method + "\"");
  }();
  return json{{"Ad", to_json(d.Ad)},
              {"Bd", to_json(d.Bd)},
              {"Cd", to_json(d.Cd)},
              {"Dd", to_json(d.Dd)},
              {"Ts", d.Ts}};
}

json hinf_op(const json& request) {
  core::design::GeneralizedPlant plant;
  plant.A = matrix_at(request, "A");
  plant.B1 = matrix_at(request, "B1");
  plant.B2 = matrix_at(request, "B2");
  plant.C1 = matrix_at(request, "C1");
  plant.C2 = matrix_at(request, "C2");
  plant.D11 = matrix_at(request, "D11");
  plant.D12 = matrix_at(request, "D12");
  plant.D21 = matrix_at(request, "D21");
  plant.D22 = matrix_at(request, "D22");
  const double gamma = number_at(request, "gamma");
  const core::design::HinfResult r = core::design::hinf_central(plant, gamma);
  json conditions = json::object();
  for (const auto& [name, c] : {std::pair<const char*, const core::design::HinfCondition*>{
                                    "stabilisable_detectable", &r.stabilisable_detectable},
                                {"rank_conditions", &r.rank_conditions},
                                {"a1_x_riccati", &r.a1_x_riccati},
                                {"a2_y_riccati", &r.a2_y_riccati},
                                {"a3_coupling", &r.a3_coupling},
                                {"a4_dia", &r.a4_dia}}) {
    conditions[name] = json{{"value", c->value}, {"passed", c->passed}, {"message", c->message}};
  }
  return json{{"Ak", to_json(r.Ak)},
              {"Bk", to_json(r.Bk)},
              {"Ck", to_json(r.Ck)},
              {"Dk", to_json(r.Dk)},
              {"closed_loop_poles", to_json(r.closed_loop_poles)},
              {"gamma", r.gamma},
              {"conditions", conditions}};
}

}  // namespace

Eigen::MatrixXd matrix_at(const json& request, const std::string& key) {
  const json& value = require(request, key);
  if (!value.is_array()) {
    throw RequestError(key + ": expected a matrix as an array of rows, e.g. [[1, 0], [0, 1]]");
  }
  if (value.empty()) return Eigen::MatrixXd(0, 0);
  const auto rows = static_cast<Eigen::Index>(value.size());
  Eigen::Index cols = -1;
  Eigen::MatrixXd m;
  for (Eigen::Index i = 0; i < rows; ++i) {
    const json& row = value[static_cast<std::size_t>(i)];
    const std::string where = key + "[" + std::to_string(i) + "]";
    if (!row.is_array()) throw RequestError(where + ": expected a row (an array of numbers)");
    if (cols < 0) {
      cols = static_cast<Eigen::Index>(row.size());
      m.resize(rows, cols);
    } else if (static_cast<Eigen::Index>(row.size()) != cols) {
      throw RequestError(where + ": has " + std::to_string(row.size()) + " entries, row 0 has " +
                         std::to_string(cols));
    }
    for (Eigen::Index j = 0; j < cols; ++j) {
      m(i, j) =
          finite_number(row[static_cast<std::size_t>(j)], where + "[" + std::to_string(j) + "]");
    }
  }
  return m;
}

std::vector<std::complex<double>> poles_at(const json& request, const std::string& key) {
  const json& value = require(request, key);
  if (!value.is_array()) {
    throw RequestError(key + ": expected an array of numbers or [re, im] pairs");
  }
  std::vector<std::complex<double>> poles;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const json& p = value[i];
    const std::string where = key + "[" + std::to_string(i) + "]";
    if (p.is_number()) {
      poles.emplace_back(finite_number(p, where), 0.0);
    } else if (p.is_array() && p.size() == 2) {
      poles.emplace_back(finite_number(p[0], where + "[0]"), finite_number(p[1], where + "[1]"));
    } else {
      throw RequestError(where + ": expected a number or an [re, im] pair, got " + p.dump());
    }
  }
  return poles;
}

double number_at(const json& request, const std::string& key) {
  return finite_number(require(request, key), key);
}

json to_json(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

json to_json(const Eigen::VectorXcd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i)
    out.push_back(json::array({v[i].real(), v[i].imag()}));
  return out;
}

json run_operation(std::string_view op, const json& request) {
  if (op == "care") return care_op(request);
  if (op == "place") return place_op(request);
  if (op == "c2d") return c2d_op(request);
  if (op == "hinf") return hinf_op(request);
  throw RequestError("unknown operation '" + std::string(op) + "'");
}

}  // namespace maglev::design_tool
