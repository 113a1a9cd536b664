// Image comparison inside a mask: PSNR on sRGB values clipped to [0,1] (PSNR-L), PSNR on
// linear values (PSNR-H, peak = the truth's maximum inside the mask), and SSIM (Wang et al.
// 2004, 11x11 Gaussian window, sigma 1.5, on the clipped sRGB values, averaged over channels
// and the masked pixels). PSNRs are capped at 100 dB.
#pragma once

#include <vector>

#include "relume/image.h"

namespace relume {

struct ImageMetrics {
  double psnr_l = 0;
  double psnr_h = 0;
  double ssim = 0;
  size_t pixels = 0;  // inside the mask
};

// `mask` has one byte per pixel (non-zero = compared). Images are linear RGB(A).
ImageMetrics CompareImages(const Image& rendered, const Image& truth,
                           const std::vector<uint8_t>& mask);
// Mask from an image's alpha channel (alpha >= threshold).
std::vector<uint8_t> MaskFromAlpha(const Image& rgba, float threshold = 0.5f);
// PSNR of two equal-length value arrays, with the given peak.
double Psnr(const std::vector<double>& a, const std::vector<double>& b, double peak);

}  // namespace relume
