#include "compare/spectra.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include <fftw3.h>

namespace mpapic::compare {

namespace {
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}
constexpr double two_pi = 2.0 * std::numbers::pi;

// Signed index of FFT bin m of n: m for m <= n/2, m - n above.
inline int signed_mode(int m, int n) { return m <= n / 2 ? m : m - n; }
}  // namespace

double Spectrum::total() const {
  double s = 0;
  for (double e : E) s += e * dk;
  return s;
}

double Spectrum::above(double k_cut) const {
  double s = 0;
  for (std::size_t i = 0; i < k.size(); ++i)
    if (k[i] >= k_cut) s += E[i] * dk;
  return s;
}

double hann(int i, int n) {
  double s = std::sin(std::numbers::pi * (i + 0.5) / n);
  return s * s;
}

struct SpectralAnalyzer::Plans {
  double* in = nullptr;
  fftw_complex* out = nullptr;
  fftw_plan full = nullptr;
  std::array<double*, 3> line_in{};
  std::array<fftw_complex*, 3> line_out{};
  std::array<fftw_plan, 3> line{};
  ~Plans() {
    std::lock_guard lock(planner_mutex());
    if (full) fftw_destroy_plan(full);
    for (int a = 0; a < 3; ++a) {
      if (line[a]) fftw_destroy_plan(line[a]);
      fftw_free(line_in[a]);
      fftw_free(line_out[a]);
    }
    fftw_free(in);
    fftw_free(out);
  }
};

std::vector<double> mask_edge_taper(const SampleGrid& g, const std::vector<std::uint8_t>& valid, double width) {
  const std::size_t N = g.size();
  if (valid.size() != N) throw std::invalid_argument("mask taper: mask size does not match the grid");
  std::vector<double> w(N);
  for (std::size_t p = 0; p < N; ++p) w[p] = valid[p] ? 1.0 : 0.0;
  if (!(width > 0) || std::all_of(valid.begin(), valid.end(), [](auto v) { return v != 0; })) return w;
  // Squared distance to the nearest masked point, separably (one min-plus pass per axis,
  // offsets up to R): exact wherever d <= R, which is all the ramp needs.
  const int R = int(std::ceil(width));
  const double far = 1e300;
  std::vector<double> d2(N), next(N);
  for (std::size_t p = 0; p < N; ++p) d2[p] = valid[p] ? far : 0.0;
  for (int a = 0; a < g.dim; ++a) {
    const int n = g.n[a];
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) {
          const std::array<int, 3> at{i, j, k};
          double best = d2[g.index(i, j, k)];
          for (int o = -R; o <= R; ++o) {
            if (o == 0) continue;
            std::array<int, 3> q = at;
            q[a] += o;
            if (q[a] < 0 || q[a] >= n) {
              if (!g.periodic[a]) continue;
              q[a] = (q[a] % n + n) % n;
            }
            best = std::min(best, d2[g.index(q[0], q[1], q[2])] + double(o) * o);
          }
          next[g.index(i, j, k)] = best;
        }
    std::swap(d2, next);
  }
  for (std::size_t p = 0; p < N; ++p) {
    if (!valid[p]) continue;
    const double d = std::sqrt(d2[p]);
    if (d < width) {
      const double s = std::sin(std::numbers::pi * d / (2 * width));
      w[p] = s * s;
    }
  }
  return w;
}

const std::vector<double>& SpectralAnalyzer::mask_ramp(const std::vector<std::uint8_t>& valid) {
  for (const auto& [mask, ramp] : ramp_cache_)
    if (mask == valid) return ramp;
  if (ramp_cache_.size() >= 4) ramp_cache_.erase(ramp_cache_.begin());
  ramp_cache_.emplace_back(valid, mask_edge_taper(grid_, valid, mask_taper_));
  return ramp_cache_.back().second;
}

SpectralAnalyzer::SpectralAnalyzer(const SampleGrid& grid, std::array<bool, 3> taper, unsigned fftw_flags, double mask_taper)
    : grid_(grid), taper_(taper), mask_taper_(mask_taper), plans_(std::make_unique<Plans>()),
      flags_(fftw_flags ? fftw_flags : FFTW_ESTIMATE) {
  for (int a = 0; a < 3; ++a) {
    window_[a].assign(grid.n[a], 1.0);
    if (taper[a] && a < grid.dim)
      for (int i = 0; i < grid.n[a]; ++i) window_[a][i] = hann(i, grid.n[a]);
  }
  const int nx = grid.n[0];
  std::size_t half = grid.size() / nx * (nx / 2 + 1);
  std::lock_guard lock(planner_mutex());
  plans_->in = fftw_alloc_real(grid.size());
  plans_->out = fftw_alloc_complex(half);
  // FFTW is row-major with the last index fastest: dims (nz,) ny, nx.
  int dims[3];
  for (int a = 0; a < grid.dim; ++a) dims[a] = grid.n[grid.dim - 1 - a];
  plans_->full = fftw_plan_dft_r2c(grid.dim, dims, plans_->in, plans_->out, flags_);
  for (int a = 0; a < grid.dim; ++a) {
    int n = grid.n[a];
    plans_->line_in[a] = fftw_alloc_real(n);
    plans_->line_out[a] = fftw_alloc_complex(n / 2 + 1);
    plans_->line[a] = fftw_plan_dft_r2c_1d(n, plans_->line_in[a], plans_->line_out[a], flags_);
  }
  if (!plans_->full) throw std::runtime_error("FFTW could not make a plan");
}

SpectralAnalyzer::~SpectralAnalyzer() = default;

std::vector<int> microrotation_components(int dim) { return dim == 2 ? std::vector<int>{2} : std::vector<int>{0, 1, 2}; }

Spectrum SpectralAnalyzer::shell(const std::vector<double>& velocity, const std::vector<std::uint8_t>& valid,
                                 const std::vector<int>& components) {
  const SampleGrid& g = grid_;
  const std::size_t N = g.size();
  if (velocity.size() != 3 * N || valid.size() != N) throw std::invalid_argument("shell spectrum: field size does not match the grid");
  double Lmax = 0;
  for (int a = 0; a < g.dim; ++a) Lmax = std::max(Lmax, g.length(a));
  Spectrum s;
  s.dk = two_pi / Lmax;
  double kmax = 0;
  for (int a = 0; a < g.dim; ++a) kmax += std::pow(two_pi / g.length(a) * (g.n[a] / 2), 2);
  std::size_t shells = std::size_t(std::ceil(std::sqrt(kmax) / s.dk + 0.5)) + 1;
  std::vector<double> sum(shells, 0.0);

  // Sum of window weights over valid points (the energy correction).
  const std::vector<double>& ramp = mask_ramp(valid);
  double wsum = 0;
  std::vector<double> w(N);
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        std::size_t p = g.index(i, j, k);
        w[p] = ramp[p] * window_[0][i] * window_[1][j] * window_[2][k];
        wsum += w[p] * w[p];
      }
  if (wsum == 0) throw std::invalid_argument("shell spectrum: no valid points");

  std::vector<int> comps = components;
  if (comps.empty())
    for (int c = 0; c < g.dim; ++c) comps.push_back(c);
  const int nx = g.n[0], hx = nx / 2 + 1;
  for (int c : comps) {
    for (std::size_t p = 0; p < N; ++p) plans_->in[p] = w[p] * velocity[3 * p + c];
    fftw_execute_dft_r2c(plans_->full, plans_->in, plans_->out);
    for (int k = 0; k < g.n[2]; ++k) {
      double kz = two_pi / g.length(2) * signed_mode(k, g.n[2]);
      for (int j = 0; j < g.n[1]; ++j) {
        double ky = two_pi / g.length(1) * signed_mode(j, g.n[1]);
        const fftw_complex* row = plans_->out + (std::size_t(k) * g.n[1] + j) * hx;
        for (int i = 0; i < hx; ++i) {
          // Half spectrum: modes +-kx both counted, except kx = 0 and the Nyquist mode.
          double mult = (i == 0 || (nx % 2 == 0 && i == nx / 2)) ? 1.0 : 2.0;
          double kx = two_pi / g.length(0) * i;
          double kk = std::sqrt(kx * kx + (g.dim > 1 ? ky * ky : 0) + (g.dim > 2 ? kz * kz : 0));
          std::size_t n = std::size_t(std::floor(kk / s.dk + 0.5));
          sum[n] += mult * 0.5 * (row[i][0] * row[i][0] + row[i][1] * row[i][1]);
        }
      }
    }
  }
  // sum_modes |u^|^2 = N sum_x |u_w|^2, hence the scale 1 / (N sum W).
  double scale = 1.0 / (double(N) * wsum * s.dk);
  s.k.resize(shells);
  s.E.resize(shells);
  for (std::size_t n = 0; n < shells; ++n) {
    s.k[n] = n * s.dk;
    s.E[n] = sum[n] * scale;
  }
  while (s.E.size() > 1 && s.E.back() == 0.0) s.E.pop_back(), s.k.pop_back();
  return s;
}

Spectrum SpectralAnalyzer::line(const std::vector<double>& velocity, const std::vector<std::uint8_t>& valid, int axis) {
  const SampleGrid& g = grid_;
  if (axis < 0 || axis >= g.dim) throw std::invalid_argument("line spectrum: bad axis");
  const int n = g.n[axis];
  Spectrum s;
  s.dk = two_pi / g.length(axis);
  std::vector<double> sum(n / 2 + 1, 0.0);
  std::size_t stride = axis == 0 ? 1 : axis == 1 ? std::size_t(g.n[0]) : std::size_t(g.n[0]) * g.n[1];
  std::size_t nvalid = 0;
  for (auto v : valid) nvalid += v != 0;
  if (nvalid == 0) throw std::invalid_argument("line spectrum: no valid points");
  double* in = plans_->line_in[axis];
  fftw_complex* out = plans_->line_out[axis];
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        int idx[3] = {i, j, k};
        if (idx[axis] != 0) continue;  // one line per start point
        std::size_t p0 = g.index(i, j, k);
        for (int c = 0; c < g.dim; ++c) {
          for (int m = 0; m < n; ++m) {
            std::size_t p = p0 + m * stride;
            in[m] = valid[p] ? velocity[3 * p + c] : 0.0;
          }
          fftw_execute_dft_r2c(plans_->line[axis], in, out);
          for (int m = 0; m <= n / 2; ++m) {
            double mult = (m == 0 || (n % 2 == 0 && m == n / 2)) ? 1.0 : 2.0;
            sum[m] += mult * 0.5 * (out[m][0] * out[m][0] + out[m][1] * out[m][1]) / n;
          }
        }
      }
  s.k.resize(sum.size());
  s.E.resize(sum.size());
  for (std::size_t m = 0; m < sum.size(); ++m) {
    s.k[m] = m * s.dk;
    s.E[m] = sum[m] / (double(nvalid) * s.dk);
  }
  return s;
}

GridWindow grid_window(const SampleGrid& grid, const std::vector<double>& box) {
  if (box.size() != std::size_t(2 * grid.dim)) throw std::invalid_argument("window: expected 2 * dim numbers");
  GridWindow w;
  w.grid = grid;
  for (int a = 0; a < grid.dim; ++a) {
    int lo = int(std::ceil((box[2 * a] - grid.origin[a]) / grid.h - 1e-9));
    int hi = int(std::floor((box[2 * a + 1] - grid.origin[a]) / grid.h + 1e-9));
    lo = std::max(lo, 0);
    hi = std::min(hi, grid.n[a] - 1);
    if (hi - lo + 1 < 4) throw std::invalid_argument("window: fewer than 4 grid points along an axis");
    w.first[a] = lo;
    w.grid.n[a] = hi - lo + 1;
    w.grid.origin[a] = grid.origin[a] + lo * grid.h;
    w.grid.periodic[a] = false;
    // An edge the window cuts is no wall: only a side it reaches keeps the case's type.
    if (lo > 0) w.grid.side[2 * a] = SideType::outflow;
    if (hi < grid.n[a] - 1) w.grid.side[2 * a + 1] = SideType::outflow;
  }
  return w;
}

void crop(const SampleGrid& grid, const GridWindow& w, const std::vector<double>& velocity,
          const std::vector<std::uint8_t>& valid, std::vector<double>& v_out, std::vector<std::uint8_t>& valid_out) {
  const SampleGrid& s = w.grid;
  v_out.assign(3 * s.size(), 0.0);
  valid_out.assign(s.size(), 0);
  for (int k = 0; k < s.n[2]; ++k)
    for (int j = 0; j < s.n[1]; ++j)
      for (int i = 0; i < s.n[0]; ++i) {
        std::size_t q = s.index(i, j, k), p = grid.index(i + w.first[0], j + w.first[1], k + w.first[2]);
        valid_out[q] = valid[p];
        for (int c = 0; c < 3; ++c) v_out[3 * q + c] = velocity[3 * p + c];
      }
}

Spectrum temporal_spectrum(const std::vector<double>& time, const std::vector<double>& signal) {
  if (time.size() != signal.size() || time.size() < 8) throw std::invalid_argument("temporal spectrum: need at least 8 samples");
  const int M = int(time.size());
  double t0 = time.front(), t1 = time.back();
  if (!(t1 > t0)) throw std::invalid_argument("temporal spectrum: times do not increase");
  double dt = (t1 - t0) / (M - 1);
  std::vector<double> u(M);
  std::size_t seg = 0;
  for (int i = 0; i < M; ++i) {
    double t = t0 + i * dt;
    while (seg + 2 < time.size() && time[seg + 1] < t) ++seg;
    double a = time[seg], b = time[seg + 1];
    double s = b > a ? std::clamp((t - a) / (b - a), 0.0, 1.0) : 0.0;
    u[i] = (1 - s) * signal[seg] + s * signal[seg + 1];
  }
  double mean = 0;
  for (double x : u) mean += x / M;
  double w2 = 0;
  std::vector<double> x(M);
  for (int i = 0; i < M; ++i) {
    double w = hann(i, M);
    x[i] = w * (u[i] - mean);
    w2 += w * w / M;
  }
  const std::vector<double> power = dft_power(x);
  Spectrum s;
  s.dk = 1.0 / (M * dt);
  for (int m = 0; m <= M / 2; ++m) {
    double mult = (m == 0 || (M % 2 == 0 && m == M / 2)) ? 1.0 : 2.0;
    s.k.push_back(m * s.dk);
    s.E.push_back(mult * power[m] / (double(M) * M * w2 * s.dk));
  }
  return s;
}

std::vector<double> dft_power(const std::vector<double>& x) {
  const int n = int(x.size());
  double* in;
  fftw_complex* out;
  fftw_plan plan;
  {
    std::lock_guard lock(planner_mutex());
    in = fftw_alloc_real(n);
    out = fftw_alloc_complex(n / 2 + 1);
    plan = fftw_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE);
  }
  std::copy(x.begin(), x.end(), in);
  fftw_execute(plan);
  std::vector<double> p(n / 2 + 1);
  for (int m = 0; m <= n / 2; ++m) p[m] = out[m][0] * out[m][0] + out[m][1] * out[m][1];
  {
    std::lock_guard lock(planner_mutex());
    fftw_destroy_plan(plan);
    fftw_free(in);
    fftw_free(out);
  }
  return p;
}

double peak_frequency(const Spectrum& psd) {
  std::size_t best = 0;
  for (std::size_t m = 1; m < psd.E.size(); ++m)
    if (psd.E[m] > (best ? psd.E[best] : 0.0)) best = m;
  if (best == 0) return 0.0;
  double delta = 0;
  if (best + 1 < psd.E.size() && psd.E[best - 1] > 0 && psd.E[best + 1] > 0) {
    double a = std::log(psd.E[best - 1]), b = std::log(psd.E[best]), c = std::log(psd.E[best + 1]);
    double den = a - 2 * b + c;
    if (den < 0) delta = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
  }
  return psd.k[best] + delta * psd.dk;
}

double spectral_slope(const Spectrum& s, double k_lo, double k_hi) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = 0; i < s.k.size(); ++i) {
    if (s.k[i] < k_lo || s.k[i] > k_hi || s.k[i] <= 0 || s.E[i] <= 0) continue;
    double x = std::log(s.k[i]), y = std::log(s.E[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
  }
  if (n < 2) return std::nan("");
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace mpapic::compare
