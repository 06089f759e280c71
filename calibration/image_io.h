// Reading the record's images (frames, calibration views) safely: the header is read first
// (PNG IHDR, JPEG SOF) and an image whose stated size is absurd is refused before anything
// is allocated; a decoding failure of OpenCV becomes an InputError naming the file. Every
// image of a record goes through ReadImage (here, the lowest layer with OpenCV in its API).
#pragma once

#include <opencv2/core/mat.hpp>

#include <filesystem>
#include <optional>

namespace tubescope {

// Limits on what a record's image may claim to be (a 50 Mpixel sensor is far inside them).
inline constexpr int kMaxImageSidePx = 65536;
inline constexpr long long kMaxImagePixels = 1LL << 28;  // 268 Mpixel

struct ImageHeader {
  int width = 0, height = 0;
};

// The size a PNG, JPEG or PNM header states; nullopt for other formats or a header too short
// to tell. Throws InputError naming the file when it cannot be read.
std::optional<ImageHeader> ReadImageHeader(const std::filesystem::path& file);

// cv::imread with `flags` (cv::IMREAD_*) for PNG, JPEG and PNM files only. Throws InputError
// naming the file: unreadable, another format, not decodable, or a header stating more than
// the limits above.
cv::Mat ReadImage(const std::filesystem::path& file, int flags);

}  // namespace tubescope
