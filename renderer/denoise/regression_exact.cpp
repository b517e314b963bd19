// The reference regression (regression.h): nothing shared with the fast path but the patch term.
#include <Eigen/Dense>
#include <cmath>

#include "common/parallel.h"
#include "renderer/denoise/patch_distance.h"
#include "renderer/denoise/regression.h"

namespace darkroom::denoise {

namespace {

struct Exact {
  const RegressionInput& in;
  const RegressionParams& params;
  int w, h, r, d;

  bool usable(int x, int y) const { return !in.usable || in.usable->at(x, y, 0) != 0.0f; }
  double data_weight(int x, int y) const {
    return in.data_weight ? double(in.data_weight->at(x, y, 0)) : 1.0;
  }
  // The guide's distance between centre p and neighbour q: channel distances averaged.
  double distance(int px, int py, int qx, int qy) const {
    double sum = 0;
    for (int c = 0; c < 3; ++c)
      sum += exact_patch_distance(in.guide, in.variance, c, px, py, qx, qy, params.patch_radius);
    return sum / 3.0;
  }
  // The regressors of neighbour q in the fit centred at p.
  Eigen::VectorXd regressors(int px, int py, int qx, int qy) const {
    Eigen::VectorXd x(d);
    x[0] = 1.0;
    x[1] = double(qx - px) / r;
    x[2] = double(qy - py) / r;
    for (int j = 0; j < in.features.channels; ++j)
      x[3 + j] = double(in.features.at(qx, qy, j)) - double(in.features.at(px, py, j));
    return x;
  }
};

}  // namespace

std::vector<Buffer> collaborative_regression_exact(const RegressionInput& in,
                                                   const RegressionParams& params) {
  const Exact e{in, params, in.colour.width, in.colour.height, params.window_radius,
                3 + in.features.channels};
  const int w = e.w, h = e.h, r = e.r, d = e.d;
  const int bands = int(params.bandwidths.size());

  // Fits: beta[b][p] is d x 3 (empty for unusable p).
  std::vector<std::vector<Eigen::MatrixXd>> beta(bands,
                                                 std::vector<Eigen::MatrixXd>(std::size_t(w) * h));
  parallel_for_rows(h, [&](int y0, int y1) {
    for (int py = y0; py < y1; ++py) {
      for (int px = 0; px < w; ++px) {
        if (!e.usable(px, py)) continue;
        for (int b = 0; b < bands; ++b) {
          const double inv_k2 = 1.0 / (double(params.bandwidths[b]) * params.bandwidths[b]);
          Eigen::MatrixXd a = Eigen::MatrixXd::Zero(d, d), rhs = Eigen::MatrixXd::Zero(d, 3);
          double weight_sum = 0;
          for (int qy = std::max(py - r, 0); qy <= std::min(py + r, h - 1); ++qy) {
            for (int qx = std::max(px - r, 0); qx <= std::min(px + r, w - 1); ++qx) {
              if (!e.usable(qx, qy)) continue;
              const double weight =
                  std::exp(-std::max(e.distance(px, py, qx, qy), 0.0) * inv_k2) *
                  e.data_weight(qx, qy);
              const Eigen::VectorXd x = e.regressors(px, py, qx, qy);
              Eigen::RowVector3d y(in.colour.at(qx, qy, 0), in.colour.at(qx, qy, 1),
                                   in.colour.at(qx, qy, 2));
              a += weight * x * x.transpose();
              rhs += weight * x * y;
              weight_sum += weight;
            }
          }
          for (int i = 1; i < d; ++i) a(i, i) += double(params.ridge) * weight_sum;
          beta[b][std::size_t(py) * w + px] = a.ldlt().solve(rhs);
        }
      }
    }
  }, 1);

  // Gather: every fit that covers q, weighted as in that fit.
  std::vector<Buffer> out(bands, Buffer(w, h, 3));
  parallel_for_rows(h, [&](int y0, int y1) {
    for (int qy = y0; qy < y1; ++qy) {
      for (int qx = 0; qx < w; ++qx) {
        if (!e.usable(qx, qy)) {
          for (int b = 0; b < bands; ++b)
            for (int c = 0; c < 3; ++c) out[b].at(qx, qy, c) = in.colour.at(qx, qy, c);
          continue;
        }
        std::vector<Eigen::Vector3d> sums(bands, Eigen::Vector3d::Zero());
        std::vector<double> weight_sums(bands, 0.0);
        for (int py = std::max(qy - r, 0); py <= std::min(qy + r, h - 1); ++py) {
          for (int px = std::max(qx - r, 0); px <= std::min(qx + r, w - 1); ++px) {
            if (!e.usable(px, py)) continue;
            const double dist = std::max(e.distance(px, py, qx, qy), 0.0);
            const Eigen::VectorXd x = e.regressors(px, py, qx, qy);
            for (int b = 0; b < bands; ++b) {
              const double weight =
                  std::exp(-dist / (double(params.bandwidths[b]) * params.bandwidths[b])) *
                  e.data_weight(px, py);
              sums[b] += weight * (beta[b][std::size_t(py) * w + px].transpose() * x);
              weight_sums[b] += weight;
            }
          }
        }
        for (int b = 0; b < bands; ++b)
          for (int c = 0; c < 3; ++c) out[b].at(qx, qy, c) = float(sums[b][c] / weight_sums[b]);
      }
    }
  }, 1);
  return out;
}

}  // namespace darkroom::denoise
