#include "posecast/renderer/png_io.h"

#include <png.h>

#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>

#include "posecast/core/atomic_file.h"
#include "posecast/core/file_read.h"

namespace posecast {
namespace {

// libpng reports errors through a callback that must not return: it records the message and
// jumps back to the setjmp in the function that called libpng.
struct PngErrorState {
  char message[256] = {0};
  std::jmp_buf jump;
};

void OnPngError(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof(state->message), "%s", message);
  std::longjmp(state->jump, 1);
}

void OnPngWarning(png_structp, png_const_charp) {}

// What WritePng needs of an image: its header and rows already in PNG byte order.
struct EncodedImage {
  int width = 0, height = 0, bit_depth = 8, color_type = PNG_COLOR_TYPE_RGB;
  std::vector<uint8_t> bytes;  // height rows of rowbytes each
  size_t rowbytes = 0;
};

// Encodes `image` into `file`; returns an empty string on success, else libpng's message.
// Only trivially destructible objects live between setjmp and a possible longjmp.
std::string EncodePng(FILE* file, const EncodedImage& image, std::vector<png_bytep>* rows) {
  PngErrorState state;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, OnPngError, OnPngWarning);
  if (png == nullptr) return "libpng could not allocate a writer";
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return "libpng could not allocate a header";
  }
  if (setjmp(state.jump)) {
    png_destroy_write_struct(&png, &info);
    return state.message;
  }
  png_init_io(png, file);
  // fixed settings so identical images give identical bytes
  png_set_compression_level(png, 6);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_ALL_FILTERS);
  png_set_IHDR(png, info, image.width, image.height, image.bit_depth, image.color_type,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows->data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return std::string();
}

Status WritePng(const std::string& path, EncodedImage image) {
  std::vector<png_bytep> rows(image.height);
  for (int r = 0; r < image.height; ++r) rows[r] = image.bytes.data() + r * image.rowbytes;
  AtomicFile file(path);
  POSECAST_RETURN_IF_ERROR(file.Open());
  const std::string error = EncodePng(file.file(), image, &rows);
  if (!error.empty()) return IoError(path + ": writing the PNG failed: " + error);
  return file.Commit();
}

Status CheckSize(const std::string& path, int width, int height, size_t values, size_t per_px) {
  if (width <= 0 || height <= 0 || width > (1 << 20) || height > (1 << 20)) {
    return InvalidArgumentError(path + ": image size must be positive, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  if (values != static_cast<size_t>(width) * height * per_px) {
    return InvalidArgumentError(path + ": expected " +
                                std::to_string(static_cast<size_t>(width) * height * per_px) +
                                " values for a " + std::to_string(width) + "x" +
                                std::to_string(height) + " image, got " + std::to_string(values));
  }
  return Status::Ok();
}

// A decoded PNG: rows as the libpng transforms below leave them.
struct DecodedImage {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0;
  std::vector<uint8_t> bytes;
  size_t rowbytes = 0;
};

enum class Want { kRgb8, kGray16, kGray8 };

// the largest image ReadPng* decodes: 16384 x 16384, the largest sensor preset's frame
constexpr uint64_t kMaxReadPixels = uint64_t{1} << 28;
// the largest ancillary chunk libpng may allocate, and the largest PNG file read
constexpr png_alloc_size_t kMaxChunkBytes = png_alloc_size_t{8} << 20;
constexpr uint64_t kMaxPngFileBytes = uint64_t{2} << 30;

// Decodes `file` (signature already checked and consumed) into `out`. Returns an empty string on
// success, else a message. `rows` and `out` are owned by the caller, so a longjmp skips no
// destructor.
std::string DecodePng(FILE* file, Want want, DecodedImage* out, std::vector<png_bytep>* rows) {
  PngErrorState state;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, OnPngError, OnPngWarning);
  if (png == nullptr) return "libpng could not allocate a reader";
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return "libpng could not allocate a header";
  }
  if (setjmp(state.jump)) {
    png_destroy_read_struct(&png, &info, nullptr);
    return state.message;
  }
  png_init_io(png, file);
  png_set_sig_bytes(png, 8);
  // libpng's own bounds, set here rather than trusted from its build: no dimension above 10^6
  // (the pixel count is checked below, with a clearer message), no ancillary chunk (text, ICC
  // profile, also once inflated) above 8 MiB, and few of them
  png_set_user_limits(png, 1000000, 1000000);
  png_set_chunk_malloc_max(png, kMaxChunkBytes);
  png_set_chunk_cache_max(png, 256);
  png_read_info(png, info);
  int interlace = 0;
  png_get_IHDR(png, info, &out->width, &out->height, &out->bit_depth, &out->color_type, &interlace,
               nullptr, nullptr);
  // the header alone must not make us allocate without bound: a few bytes can claim 10^12 pixels
  if (static_cast<uint64_t>(out->width) * out->height > kMaxReadPixels) {
    png_destroy_read_struct(&png, &info, nullptr);
    return "the image is " + std::to_string(out->width) + "x" + std::to_string(out->height) +
           ", more than the " + std::to_string(kMaxReadPixels) + " pixels posecast reads";
  }
  const int depth = out->bit_depth, type = out->color_type;
  if (want == Want::kGray16) {
    if (depth != 16 || type != PNG_COLOR_TYPE_GRAY) {
      png_destroy_read_struct(&png, &info, nullptr);
      return "expected a 16-bit grayscale PNG, found bit depth " + std::to_string(depth) +
             " colour type " + std::to_string(type);
    }
  } else if (want == Want::kGray8) {
    if (depth != 8 || type != PNG_COLOR_TYPE_GRAY) {
      png_destroy_read_struct(&png, &info, nullptr);
      return "expected an 8-bit grayscale PNG, found bit depth " + std::to_string(depth) +
             " colour type " + std::to_string(type);
    }
  } else {
    if (depth == 16) {
      png_destroy_read_struct(&png, &info, nullptr);
      return "expected an 8-bit PNG, found a 16-bit one";
    }
    if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (type == PNG_COLOR_TYPE_GRAY || type == PNG_COLOR_TYPE_GRAY_ALPHA) {
      png_set_expand_gray_1_2_4_to_8(png);
      png_set_gray_to_rgb(png);
    }
    if (type & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  }
  if (interlace != PNG_INTERLACE_NONE) png_set_interlace_handling(png);
  png_read_update_info(png, info);
  out->rowbytes = png_get_rowbytes(png, info);
  const size_t channels = want == Want::kGray16 ? 2 : want == Want::kGray8 ? 1 : 3;
  const size_t expected = channels * static_cast<size_t>(out->width);
  if (out->rowbytes != expected) {
    png_destroy_read_struct(&png, &info, nullptr);
    return "unexpected row size " + std::to_string(out->rowbytes) + " after conversion";
  }
  out->bytes.resize(out->rowbytes * out->height);
  rows->resize(out->height);
  for (png_uint_32 r = 0; r < out->height; ++r) (*rows)[r] = out->bytes.data() + r * out->rowbytes;
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return std::string();
}

// Walks the chunk headers after the signature: each chunk's data must lie inside the file.
// libpng allocates a chunk's claimed length before it finds the file too short (a zTXt chunk
// of 0x7fffffff bytes took 2 GB in spite of its limits). Returns "" or the problem.
std::string CheckChunkLengths(FILE* file, uint64_t size) {
  uint64_t at = 8;
  while (at + 12 <= size) {
    unsigned char head[8];
    if (std::fseek(file, static_cast<long>(at), SEEK_SET) != 0 || std::fread(head, 1, 8, file) != 8)
      return "cannot read the chunk header at byte " + std::to_string(at);
    const uint64_t length = uint64_t{head[0]} << 24 | uint64_t{head[1]} << 16 |
                            uint64_t{head[2]} << 8 | uint64_t{head[3]};
    const std::string type(reinterpret_cast<const char*>(head + 4), 4);
    // the data and its 4-byte CRC must fit in what follows the 8-byte chunk header
    if (length + 4 > size - at - 8)
      return "chunk '" + type + "' at byte " + std::to_string(at) + " claims " +
             std::to_string(length) + " bytes, the file has " + std::to_string(size - at - 8) +
             " after its header";
    at += 12 + length;
    if (type == "IEND") break;
  }
  std::fseek(file, 8, SEEK_SET);
  return std::string();
}

StatusOr<DecodedImage> ReadPng(const std::string& path, Want want) {
  POSECAST_ASSIGN_OR_RETURN(const uint64_t size, CheckInputFile(path, kMaxPngFileBytes, "PNG"));
  FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    const Status error = errno == ENOENT ? NotFoundError(path + ": no such file")
                                         : IoError(path + ": cannot open: " + std::strerror(errno));
    return error;
  }
  png_byte signature[8] = {0};
  if (std::fread(signature, 1, 8, file) != 8 || png_sig_cmp(signature, 0, 8) != 0) {
    std::fclose(file);
    return InvalidArgumentError(path + ": not a PNG file (bad signature)");
  }
  if (const std::string bad = CheckChunkLengths(file, size); !bad.empty()) {
    std::fclose(file);
    return InvalidArgumentError(path + ": " + bad);
  }
  DecodedImage image;
  std::vector<png_bytep> rows;
  const std::string error = DecodePng(file, want, &image, &rows);
  std::fclose(file);
  if (!error.empty()) return InvalidArgumentError(path + ": " + error);
  return image;
}

}  // namespace

RgbImage::RgbImage(int w, int h, uint8_t r, uint8_t g, uint8_t b)
    : width(w), height(h), rgb(3 * static_cast<size_t>(w > 0 ? w : 0) * (h > 0 ? h : 0)) {
  for (size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
  }
}

StatusOr<Gray16Image> DepthToMillimetres(int width, int height, const std::vector<float>& depth_m) {
  POSECAST_RETURN_IF_ERROR(CheckSize("depth image", width, height, depth_m.size(), 1));
  Gray16Image image;
  image.width = width;
  image.height = height;
  image.pixels.resize(depth_m.size());
  for (size_t i = 0; i < depth_m.size(); ++i) {
    const double mm = std::round(static_cast<double>(depth_m[i]) * 1000.0);
    image.pixels[i] = (std::isfinite(mm) && mm > 0 && mm <= 65535) ? static_cast<uint16_t>(mm) : 0;
  }
  return image;
}

Status WritePngRgb8(const std::string& path, const RgbImage& image) {
  POSECAST_RETURN_IF_ERROR(CheckSize(path, image.width, image.height, image.rgb.size(), 3));
  EncodedImage encoded;
  encoded.width = image.width;
  encoded.height = image.height;
  encoded.bit_depth = 8;
  encoded.color_type = PNG_COLOR_TYPE_RGB;
  encoded.rowbytes = 3 * static_cast<size_t>(image.width);
  encoded.bytes = image.rgb;
  return WritePng(path, std::move(encoded));
}

Status WritePngGray16(const std::string& path, const Gray16Image& image) {
  POSECAST_RETURN_IF_ERROR(CheckSize(path, image.width, image.height, image.pixels.size(), 1));
  EncodedImage encoded;
  encoded.width = image.width;
  encoded.height = image.height;
  encoded.bit_depth = 16;
  encoded.color_type = PNG_COLOR_TYPE_GRAY;
  encoded.rowbytes = 2 * static_cast<size_t>(image.width);
  encoded.bytes.resize(2 * image.pixels.size());
  // PNG samples are big-endian whatever the host
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    encoded.bytes[2 * i] = static_cast<uint8_t>(image.pixels[i] >> 8);
    encoded.bytes[2 * i + 1] = static_cast<uint8_t>(image.pixels[i] & 0xff);
  }
  return WritePng(path, std::move(encoded));
}

Status WritePngGray8(const std::string& path, int width, int height,
                     const std::vector<uint8_t>& pixels) {
  POSECAST_RETURN_IF_ERROR(CheckSize(path, width, height, pixels.size(), 1));
  EncodedImage encoded;
  encoded.width = width;
  encoded.height = height;
  encoded.bit_depth = 8;
  encoded.color_type = PNG_COLOR_TYPE_GRAY;
  encoded.rowbytes = static_cast<size_t>(width);
  encoded.bytes = pixels;
  return WritePng(path, std::move(encoded));
}

StatusOr<RgbImage> ReadPngRgb8(const std::string& path) {
  POSECAST_ASSIGN_OR_RETURN(DecodedImage decoded, ReadPng(path, Want::kRgb8));
  RgbImage image;
  image.width = static_cast<int>(decoded.width);
  image.height = static_cast<int>(decoded.height);
  image.rgb = std::move(decoded.bytes);
  return image;
}

StatusOr<Gray16Image> ReadPngGray16(const std::string& path) {
  POSECAST_ASSIGN_OR_RETURN(DecodedImage decoded, ReadPng(path, Want::kGray16));
  Gray16Image image;
  image.width = static_cast<int>(decoded.width);
  image.height = static_cast<int>(decoded.height);
  image.pixels.resize(static_cast<size_t>(image.width) * image.height);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    image.pixels[i] = static_cast<uint16_t>((decoded.bytes[2 * i] << 8) | decoded.bytes[2 * i + 1]);
  }
  return image;
}

StatusOr<Gray8Image> ReadPngGray8(const std::string& path) {
  POSECAST_ASSIGN_OR_RETURN(DecodedImage decoded, ReadPng(path, Want::kGray8));
  Gray8Image image;
  image.width = static_cast<int>(decoded.width);
  image.height = static_cast<int>(decoded.height);
  image.pixels = std::move(decoded.bytes);
  return image;
}

}  // namespace posecast
