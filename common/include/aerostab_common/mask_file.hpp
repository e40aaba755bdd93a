// mask_file.hpp — the validity masks of a rendered clip in one file
// (aerohost --mask FILE writes it, aeroeval reads it). Each output pixel is
// 0 (empty: only border paint), 1 (filled from other frames, border=fill) or
// 2 (the frame's own input); see the ABI's render_mask.
//
// Format: the text line "aerostab-mask 1 WIDTH HEIGHT\n", then one record a
// frame in output order: the frame's index (int64, little-endian), the byte
// count of its runs (uint32, little-endian), then its runs over the pixels in
// raster order: a value byte and the run's length as an unsigned LEB128
// varint (7 bits a byte, low first). The runs of a frame cover exactly
// WIDTH x HEIGHT pixels. A border is a few runs a row: a 640x480 mask takes
// about 2 KB.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace aerostab_common {

// The runs of a width x height mask whose rows lie `stride` bytes apart.
std::vector<uint8_t> encode_mask_runs(const uint8_t* mask, int width, int height, int stride);
// Decodes runs into width*height bytes; false when they do not cover it exactly.
bool decode_mask_runs(const uint8_t* runs, size_t size, int width, int height, std::vector<uint8_t>& mask);

class MaskFileWriter {
public:
    // Opens `path` (a temporary name: the caller renames it when complete) and writes the header.
    // ok() is false when it cannot.
    MaskFileWriter(const std::string& path, int width, int height);
    ~MaskFileWriter();
    MaskFileWriter(const MaskFileWriter&) = delete;
    MaskFileWriter& operator=(const MaskFileWriter&) = delete;
    bool ok() const { return f_ && !failed_; }
    void write(int64_t index, const uint8_t* mask, int stride);
    bool close();  // flushes and closes; false when any write failed

private:
    std::FILE* f_ = nullptr;
    int width_, height_;
    bool failed_ = false;
};

class MaskFileReader {
public:
    explicit MaskFileReader(const std::string& path);  // error() says why it cannot be read
    ~MaskFileReader();
    MaskFileReader(const MaskFileReader&) = delete;
    MaskFileReader& operator=(const MaskFileReader&) = delete;
    const std::string& error() const { return error_; }
    int width() const { return width_; }
    int height() const { return height_; }
    // The next frame's mask (width*height bytes); false at the end or on damage (then error() is set).
    bool next(int64_t& index, std::vector<uint8_t>& mask);

private:
    std::FILE* f_ = nullptr;
    int width_ = 0, height_ = 0;
    std::string error_;
};

}  // namespace aerostab_common
