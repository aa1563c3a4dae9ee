#include "wk.h"

#include <cmath>
#include <unsupported/Eigen/FFT>

namespace plant_test {

std::complex<double> wk(double f) {
  using C = std::complex<double>;
  const double w1 = 2 * M_PI * 0.4, w2 = 2 * M_PI * 100.0, w3 = 2 * M_PI * 12.5, w4 = 2 * M_PI * 12.5;
  const double w5 = 2 * M_PI * 2.37, w6 = 2 * M_PI * 3.35, Q4 = 0.63, Q5 = 0.91, Q6 = 0.91;
  const C s(0.0, 2 * M_PI * f);
  const C hh = s * s / (s * s + std::sqrt(2.0) * w1 * s + w1 * w1);
  const C hl = w2 * w2 / (s * s + std::sqrt(2.0) * w2 * s + w2 * w2);
  const C ht = (1.0 + s / w3) / (1.0 + s / (Q4 * w4) + s * s / (w4 * w4));
  const C hs = (s * s + s * w5 / Q5 + w5 * w5) / (s * s + s * w6 / Q6 + w6 * w6);
  return hh * hl * ht * hs;
}

namespace {
// Largest n' <= n with prime factors 2, 3, 5 only (kissfft is slow for large prime factors).
size_t smooth_length(size_t n) {
  for (size_t m = n; m > 1; --m) {
    size_t k = m;
    for (size_t p : {2u, 3u, 5u})
      while (k % p == 0) k /= p;
    if (k == 1) return m;
  }
  return n;
}
}  // namespace

double a_w(const std::vector<double> &acc_in, double fs) {
  // the record is cut to a 2-3-5-smooth length (drops < 0.1 % of a 10 s record) for the FFT
  const std::vector<double> acc(acc_in.begin(), acc_in.begin() + long(smooth_length(acc_in.size())));
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> X;
  fft.fwd(X, acc);
  const size_t N = acc.size();
  double sum = 0.0;
  for (size_t k = 0; k < N; ++k) {
    const double f = (k <= N / 2 ? double(k) : double(k) - double(N)) * fs / double(N);
    sum += std::norm(X[k]) * std::norm(wk(std::fabs(f)));
  }
  return std::sqrt(sum) / double(N);
}

double rms(const std::vector<double> &x) {
  double s = 0;
  for (double v : x) s += v * v;
  return std::sqrt(s / double(x.size()));
}

void welch(const std::vector<double> &x, double fs, size_t n, std::vector<double> *f, std::vector<double> *P) {
  Eigen::FFT<double> fft;
  std::vector<double> w(n), seg(n);
  double wss = 0;
  for (size_t i = 0; i < n; ++i) {
    w[i] = 0.5 - 0.5 * std::cos(2 * M_PI * double(i) / double(n));
    wss += w[i] * w[i];
  }
  P->assign(n / 2 + 1, 0.0);
  f->resize(n / 2 + 1);
  for (size_t k = 0; k <= n / 2; ++k) (*f)[k] = double(k) * fs / double(n);
  size_t nseg = 0;
  std::vector<std::complex<double>> X;
  for (size_t st = 0; st + n <= x.size(); st += n / 2) {
    double mean = 0;
    for (size_t i = 0; i < n; ++i) mean += x[st + i];
    mean /= double(n);
    for (size_t i = 0; i < n; ++i) seg[i] = (x[st + i] - mean) * w[i];
    fft.fwd(X, seg);
    for (size_t k = 0; k <= n / 2; ++k) (*P)[k] += std::norm(X[k]) * ((k == 0 || k == n / 2) ? 1.0 : 2.0) / (fs * wss);
    ++nseg;
  }
  for (auto &p : *P) p /= double(nseg);
}

double peak_frequency(const std::vector<double> &x, double fs, double lo, double hi) {
  const size_t n0 = x.size();
  size_t n = 1;
  while (n < 8 * n0) n <<= 1;
  std::vector<double> buf(n, 0.0);
  double mean = 0;
  for (double v : x) mean += v;
  mean /= double(n0);
  for (size_t i = 0; i < n0; ++i) buf[i] = (x[i] - mean) * (0.5 - 0.5 * std::cos(2 * M_PI * double(i) / double(n0)));
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> X;
  fft.fwd(X, buf);
  size_t best = 0;
  double bv = -1;
  for (size_t k = 1; k + 1 < n / 2; ++k) {
    const double f = double(k) * fs / double(n);
    if (f < lo || f > hi) continue;
    if (std::abs(X[k]) > bv) {
      bv = std::abs(X[k]);
      best = k;
    }
  }
  const double a = std::log(std::abs(X[best - 1])), b = std::log(std::abs(X[best])), c = std::log(std::abs(X[best + 1]));
  const double d = 0.5 * (a - c) / (a - 2 * b + c);
  return (double(best) + d) * fs / double(n);
}

}  // namespace plant_test
