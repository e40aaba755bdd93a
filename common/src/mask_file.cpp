#include "aerostab_common/mask_file.hpp"

#include <cerrno>
#include <cstring>

namespace aerostab_common {

namespace {

void put_varint(std::vector<uint8_t>& out, uint64_t v) {
    while (v >= 0x80) {
        out.push_back(static_cast<uint8_t>(v | 0x80));
        v >>= 7;
    }
    out.push_back(static_cast<uint8_t>(v));
}

void put_le(std::FILE* f, uint64_t v, int bytes, bool& failed) {
    uint8_t b[8];
    for (int i = 0; i < bytes; ++i) b[i] = static_cast<uint8_t>(v >> (8 * i));
    if (std::fwrite(b, 1, static_cast<size_t>(bytes), f) != static_cast<size_t>(bytes)) failed = true;
}

bool get_le(std::FILE* f, uint64_t& v, int bytes) {
    uint8_t b[8];
    if (std::fread(b, 1, static_cast<size_t>(bytes), f) != static_cast<size_t>(bytes)) return false;
    v = 0;
    for (int i = 0; i < bytes; ++i) v |= uint64_t(b[i]) << (8 * i);
    return true;
}

}  // namespace

std::vector<uint8_t> encode_mask_runs(const uint8_t* mask, int width, int height, int stride) {
    std::vector<uint8_t> out;
    uint8_t value = 0;
    uint64_t run = 0;
    for (int y = 0; y < height; ++y) {
        const uint8_t* row = mask + static_cast<size_t>(y) * static_cast<size_t>(stride);
        for (int x = 0; x < width; ++x) {
            if (run > 0 && row[x] == value) {
                ++run;
                continue;
            }
            if (run > 0) {
                out.push_back(value);
                put_varint(out, run);
            }
            value = row[x];
            run = 1;
        }
    }
    if (run > 0) {
        out.push_back(value);
        put_varint(out, run);
    }
    return out;
}

bool decode_mask_runs(const uint8_t* runs, size_t size, int width, int height, std::vector<uint8_t>& mask) {
    const size_t total = static_cast<size_t>(width) * static_cast<size_t>(height);
    mask.clear();
    mask.reserve(total);
    size_t i = 0;
    while (i < size) {
        const uint8_t value = runs[i++];
        uint64_t run = 0;
        int shift = 0;
        for (;;) {
            if (i >= size || shift > 56) return false;
            const uint8_t b = runs[i++];
            run |= uint64_t(b & 0x7f) << shift;
            shift += 7;
            if (!(b & 0x80)) break;
        }
        if (run == 0 || run > total - mask.size()) return false;
        mask.insert(mask.end(), static_cast<size_t>(run), value);
    }
    return mask.size() == total;
}

MaskFileWriter::MaskFileWriter(const std::string& path, int width, int height) : width_(width), height_(height) {
    f_ = std::fopen(path.c_str(), "wb");
    if (f_ && std::fprintf(f_, "aerostab-mask 1 %d %d\n", width, height) < 0) failed_ = true;
}

MaskFileWriter::~MaskFileWriter() {
    if (f_) std::fclose(f_);
}

void MaskFileWriter::write(int64_t index, const uint8_t* mask, int stride) {
    if (!ok()) return;
    const std::vector<uint8_t> runs = encode_mask_runs(mask, width_, height_, stride);
    put_le(f_, static_cast<uint64_t>(index), 8, failed_);
    put_le(f_, runs.size(), 4, failed_);
    if (std::fwrite(runs.data(), 1, runs.size(), f_) != runs.size()) failed_ = true;
}

bool MaskFileWriter::close() {
    if (!f_) return false;
    const bool flushed = std::fflush(f_) == 0;
    const bool closed = std::fclose(f_) == 0;
    f_ = nullptr;
    return flushed && closed && !failed_;
}

MaskFileReader::MaskFileReader(const std::string& path) {
    f_ = std::fopen(path.c_str(), "rb");
    if (!f_) {
        error_ = "cannot read mask file '" + path + "': " + std::strerror(errno);
        return;
    }
    int version = 0;
    if (std::fscanf(f_, "aerostab-mask %d %d %d", &version, &width_, &height_) != 3 || std::fgetc(f_) != '\n' ||
        version != 1 || width_ < 1 || height_ < 1 || width_ > 32768 || height_ > 32768)
        error_ = "'" + path + "' is not an aerostab mask file (version 1)";
}

MaskFileReader::~MaskFileReader() {
    if (f_) std::fclose(f_);
}

bool MaskFileReader::next(int64_t& index, std::vector<uint8_t>& mask) {
    if (!f_ || !error_.empty()) return false;
    uint64_t idx = 0, n = 0;
    if (!get_le(f_, idx, 8)) return false;  // the end
    if (!get_le(f_, n, 4) || n > (uint64_t(1) << 31)) {
        error_ = "mask file damaged (a record is cut)";
        return false;
    }
    std::vector<uint8_t> runs(static_cast<size_t>(n));
    if (std::fread(runs.data(), 1, runs.size(), f_) != runs.size() ||
        !decode_mask_runs(runs.data(), runs.size(), width_, height_, mask)) {
        error_ = "mask file damaged (the runs of frame " + std::to_string(idx) + ")";
        return false;
    }
    index = static_cast<int64_t>(idx);
    return true;
}

}  // namespace aerostab_common
