#include "calibration/image_io.h"

#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <string>

#include <fmt/core.h>

#include "core/util/error.h"

namespace tubescope {
namespace {

std::uint32_t BigEndian32(const unsigned char* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
         std::uint32_t(p[3]);
}

// PNG: 8-byte signature, then the IHDR chunk (length, "IHDR", width, height).
std::optional<ImageHeader> PngHeader(std::ifstream& in) {
  std::array<unsigned char, 24> h{};
  in.seekg(0);
  in.read(reinterpret_cast<char*>(h.data()), h.size());
  if (in.gcount() < 24) return std::nullopt;
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  for (int i = 0; i < 8; ++i) {
    if (h[i] != kSignature[i]) return std::nullopt;
  }
  if (h[12] != 'I' || h[13] != 'H' || h[14] != 'D' || h[15] != 'R') return ImageHeader{-1, -1};
  const std::uint32_t w = BigEndian32(&h[16]), hh = BigEndian32(&h[20]);
  // PNG limits sizes to 2^31 - 1; anything larger is damage.
  return ImageHeader{w > 0x7fffffffu ? -1 : static_cast<int>(w),
                     hh > 0x7fffffffu ? -1 : static_cast<int>(hh)};
}

// JPEG: markers after SOI up to the first start-of-frame (SOF0..SOF15 but DHT, JPG, DAC).
std::optional<ImageHeader> JpegHeader(std::ifstream& in) {
  in.clear();
  in.seekg(0);
  unsigned char soi[2];
  in.read(reinterpret_cast<char*>(soi), 2);
  if (in.gcount() < 2 || soi[0] != 0xff || soi[1] != 0xd8) return std::nullopt;
  for (int markers = 0; markers < 1000; ++markers) {
    unsigned char m[4];
    in.read(reinterpret_cast<char*>(m), 4);
    if (in.gcount() < 4 || m[0] != 0xff) return std::nullopt;  // OpenCV will judge it
    const int marker = m[1], length = (m[2] << 8) | m[3];
    if (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc) {
      unsigned char sof[5];
      in.read(reinterpret_cast<char*>(sof), 5);
      if (in.gcount() < 5) return std::nullopt;
      return ImageHeader{(sof[3] << 8) | sof[4], (sof[1] << 8) | sof[2]};
    }
    if (length < 2) return std::nullopt;
    in.seekg(length - 2, std::ios::cur);
  }
  return std::nullopt;
}

// PNM (PBM/PGM/PPM, P1-P6): "P<n>", then width and height as text (comments start with #).
std::optional<ImageHeader> PnmHeader(std::ifstream& in) {
  in.clear();
  in.seekg(0);
  char magic[2] = {0, 0};
  in.read(magic, 2);
  if (in.gcount() < 2 || magic[0] != 'P' || magic[1] < '1' || magic[1] > '6') return std::nullopt;
  // As OpenCV recognises PNM (whitespace after the magic), so that no other decoder of its
  // gets the file.
  int c = in.get();
  if (!std::isspace(c)) return std::nullopt;
  long long size[2] = {-1, -1};
  for (long long& v : size) {
    for (int guard = 0; guard < 4096 && (std::isspace(c) || c == '#'); ++guard) {
      if (c == '#') {
        while (c != '\n' && c != EOF) c = in.get();
      }
      c = in.get();
    }
    if (!std::isdigit(c)) return ImageHeader{-1, -1};
    v = 0;
    for (int digits = 0; std::isdigit(c) && digits < 12; ++digits, c = in.get()) {
      v = 10 * v + (c - '0');
    }
    if (!std::isspace(c) && c != '#') return ImageHeader{-1, -1};
  }
  const auto clamp = [](long long v) { return v > 0x7fffffff ? -1 : static_cast<int>(v); };
  return ImageHeader{clamp(size[0]), clamp(size[1])};
}

}  // namespace

std::optional<ImageHeader> ReadImageHeader(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot be read");
  if (auto png = PngHeader(in)) return png;
  if (auto jpeg = JpegHeader(in)) return jpeg;
  return PnmHeader(in);
}

cv::Mat ReadImage(const std::filesystem::path& file, int flags) {
  // Only the formats a record uses: OpenCV would otherwise try every codec it has (DICOM,
  // JPEG 2000, HDR, ...), and fuzzing found those allocating 4 GB for a 9 KB file.
  const auto h = ReadImageHeader(file);
  if (!h) {
    throw InputError(file, "",
                     "not a PNG, JPEG or PNM (PGM/PPM) image (or its header is cut short)");
  }
  {
    const long long pixels = static_cast<long long>(h->width) * h->height;
    if (h->width < 1 || h->height < 1 || h->width > kMaxImageSidePx ||
        h->height > kMaxImageSidePx || pixels > kMaxImagePixels) {
      throw InputError(file, "",
                       fmt::format("the image header states {} x {} pixels; expected 1 to {} per "
                                   "side and at most {} Mpixel (a damaged file?)",
                                   h->width, h->height, kMaxImageSidePx, kMaxImagePixels >> 20));
    }
  }
  cv::Mat img;
  try {
    img = cv::imread(file.string(), flags);
  } catch (const cv::Exception& e) {
    throw InputError(file, "", std::string("cannot be decoded as an image (") + e.err + ")");
  }
  if (img.empty()) {
    throw InputError(file, "", "not an image OpenCV can decode (damaged, or another format)");
  }
  return img;
}

}  // namespace tubescope
