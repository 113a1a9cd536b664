// Masked image metrics for the evaluation against path-traced truth (METHOD.md §7).
// PSNR is capped at kMaxPsnr dB so identical images give a finite, JSON-friendly number.
#include "relume/metrics.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "relume/error.h"

namespace relume {
namespace {

constexpr double kMaxPsnr = 100.0;

double PsnrFromMse(double mse, double peak) {
  if (mse <= 0.0) return kMaxPsnr;
  return std::min(kMaxPsnr, 10.0 * std::log10(peak * peak / mse));
}

float ToSrgb(float linear) { return LinearToSrgb(std::clamp(linear, 0.0f, 1.0f)); }

// One channel of an image as sRGB-encoded, clipped doubles.
cv::Mat SrgbChannel(const Image& img, int c) {
  cv::Mat m(img.height, img.width, CV_64F);
  for (int y = 0; y < img.height; ++y) {
    double* row = m.ptr<double>(y);
    for (int x = 0; x < img.width; ++x) row[x] = ToSrgb(img.At(x, y, c));
  }
  return m;
}

// SSIM map of one channel (Wang et al. 2004, eq. 13), local statistics over the whole image.
cv::Mat SsimMap(const cv::Mat& a, const cv::Mat& b) {
  constexpr double kC1 = 0.01 * 0.01, kC2 = 0.03 * 0.03;
  const auto blur = [](const cv::Mat& m) {
    cv::Mat out;
    cv::GaussianBlur(m, out, cv::Size(11, 11), 1.5, 1.5, cv::BORDER_REFLECT);
    return out;
  };
  const cv::Mat mu_a = blur(a), mu_b = blur(b);
  const cv::Mat mu_aa = mu_a.mul(mu_a), mu_bb = mu_b.mul(mu_b), mu_ab = mu_a.mul(mu_b);
  const cv::Mat var_a = blur(a.mul(a)) - mu_aa;
  const cv::Mat var_b = blur(b.mul(b)) - mu_bb;
  const cv::Mat cov = blur(a.mul(b)) - mu_ab;
  cv::Mat num = (2.0 * mu_ab + kC1).mul(2.0 * cov + kC2);
  cv::Mat den = (mu_aa + mu_bb + kC1).mul(var_a + var_b + kC2);
  cv::Mat ssim;
  cv::divide(num, den, ssim);
  return ssim;
}

}  // namespace

double Psnr(const std::vector<double>& a, const std::vector<double>& b, double peak) {
  if (a.size() != b.size()) Fail("Psnr: {} values against {}", a.size(), b.size());
  if (a.empty()) Fail("Psnr: no values");
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return PsnrFromMse(sum / double(a.size()), peak);
}

ImageMetrics CompareImages(const Image& rendered, const Image& truth,
                           const std::vector<uint8_t>& mask) {
  if (rendered.width != truth.width || rendered.height != truth.height) {
    Fail("CompareImages: rendered {}x{} against truth {}x{}", rendered.width, rendered.height,
         truth.width, truth.height);
  }
  if (rendered.channels < 3 || truth.channels < 3) {
    Fail("CompareImages: need RGB, got {} and {} channels", rendered.channels, truth.channels);
  }
  const size_t n = size_t(truth.width) * truth.height;
  if (mask.size() != n) Fail("CompareImages: mask has {} entries for {} pixels", mask.size(), n);

  ImageMetrics m;
  double se_srgb = 0.0, se_linear = 0.0, peak = 0.0;
  for (int y = 0; y < truth.height; ++y) {
    for (int x = 0; x < truth.width; ++x) {
      if (!mask[size_t(y) * truth.width + x]) continue;
      ++m.pixels;
      for (int c = 0; c < 3; ++c) {
        const float r = rendered.At(x, y, c), t = truth.At(x, y, c);
        const double ds = double(ToSrgb(r)) - ToSrgb(t);
        const double dl = double(r) - t;
        se_srgb += ds * ds;
        se_linear += dl * dl;
        peak = std::max(peak, double(t));
      }
    }
  }
  // An empty mask leaves everything at zero; callers check `pixels`.
  if (m.pixels == 0) return m;
  const double count = 3.0 * m.pixels;
  m.psnr_l = PsnrFromMse(se_srgb / count, 1.0);
  // A black truth has no dynamic range to measure against; fall back to peak 1.
  m.psnr_h = PsnrFromMse(se_linear / count, peak > 0.0 ? peak : 1.0);

  double ssim_sum = 0.0;
  for (int c = 0; c < 3; ++c) {
    const cv::Mat ssim = SsimMap(SrgbChannel(rendered, c), SrgbChannel(truth, c));
    for (int y = 0; y < truth.height; ++y) {
      const double* row = ssim.ptr<double>(y);
      const uint8_t* mrow = &mask[size_t(y) * truth.width];
      for (int x = 0; x < truth.width; ++x) {
        if (mrow[x]) ssim_sum += row[x];
      }
    }
  }
  m.ssim = ssim_sum / count;
  return m;
}

std::vector<uint8_t> MaskFromAlpha(const Image& rgba, float threshold) {
  if (rgba.channels < 4) Fail("MaskFromAlpha: image has {} channels, no alpha", rgba.channels);
  std::vector<uint8_t> mask(size_t(rgba.width) * rgba.height);
  for (int y = 0; y < rgba.height; ++y) {
    for (int x = 0; x < rgba.width; ++x) {
      mask[size_t(y) * rgba.width + x] = rgba.At(x, y, 3) >= threshold ? 1 : 0;
    }
  }
  return mask;
}

}  // namespace relume
