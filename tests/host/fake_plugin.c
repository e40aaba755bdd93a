/*
 * fake_plugin.c — a tiny aerostab plugin for testing aerohost (not the real
 * stabilizer). Built in variants by tests/host/CMakeLists.txt:
 *   (default)               pass-through: render copies in -> out
 *   FAKE_ABI_VERSION=99     its table says abi_version 99 (and is returned anyway)
 *   FAKE_RETURN_NULL        the entry point returns NULL (as for a version mismatch)
 *
 * Parameters:
 *   log            string  path of the "log": end_analysis writes what pass 1 saw
 *                          (frame count, size, ...), begin_render reads it back
 *   range          int     0..10, default 5; does nothing (tests out-of-range values)
 *   invert         bool    render 255-x instead of x (proves pass 2 output is the plugin's)
 *   fail_render_at int     render_frame fails at this index (-1 = never)
 * Read-only (get_param): log_frames (pass 2), stage_times (made-up stage
 * totals, "frames=N fake_look=..." after pass 1, "frames=N fake_copy=..." in
 * pass 2, 0.5 ms a frame).
 * Any other name is UNKNOWN_PARAM (e.g. "bogus").
 *
 * It checks what the host hands it: frame geometry equal to the stream info,
 * BGR24 or a planar YUV format (supports_pixfmt says yes to every format of
 * the header), and pass-1 indices 0,1,2... in order. The log records the
 * pixel format, range and chroma siting the host chose. get_param("log_frames")
 * gives the log's frame count after begin_render, as the real plugin does.
 */
#include "aerostab_plugin.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct aerostab_instance {
    char log[4096];
    int range;
    int invert;
    long long fail_render_at;
    aerostab_stream_info info;
    int analyzing, rendering;
    long long frames;      /* pass 1: frames seen */
    long long log_frames;  /* pass 2: frames in the log */
    long long rendered;    /* pass 2: render_frame calls that succeeded */
    double first_ts, last_ts;
    char error[1024];
};

static char g_error[1024] = "";

static aerostab_status fail(aerostab_instance *inst, aerostab_status st, const char *fmt, ...) {
    char *buf = inst ? inst->error : g_error;
    size_t n = inst ? sizeof inst->error : sizeof g_error;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, n, fmt, ap);
    va_end(ap);
    return st;
}

static const char *fake_version(void) { return "fake-plugin 1.0 (tests/host)"; }

static aerostab_instance *fake_create(void) {
    aerostab_instance *inst = (aerostab_instance *)calloc(1, sizeof *inst);
    if (!inst) return NULL;
    inst->range = 5;
    inst->fail_render_at = -1;
    return inst;
}

static void fake_destroy(aerostab_instance *inst) { free(inst); }

static const aerostab_param_info g_params[] = {
    {"log", AEROSTAB_PARAM_STRING, "", 0, 0, NULL, "path of the pass-1 log"},
    {"range", AEROSTAB_PARAM_INT, "5", 0, 10, NULL, "an integer that must be 0..10"},
    {"invert", AEROSTAB_PARAM_BOOL, "0", 0, 1, NULL, "render the negative"},
    {"fail_render_at", AEROSTAB_PARAM_INT, "-1", -1, 1e9, NULL, "render_frame fails at this frame index"},
};

static int fake_param_count(void) { return (int)(sizeof g_params / sizeof g_params[0]); }

static aerostab_status fake_param_info(int index, aerostab_param_info *out) {
    if (!out || index < 0 || index >= fake_param_count())
        return fail(NULL, AEROSTAB_ERR_INVALID_ARGUMENT, "no parameter #%d", index);
    *out = g_params[index];
    return AEROSTAB_OK;
}

static int parse_int(const char *v, long long *out) {
    char *end = NULL;
    errno = 0;
    long long n = strtoll(v, &end, 10);
    if (!*v || *end || errno) return 0;
    *out = n;
    return 1;
}

static aerostab_status fake_set_param(aerostab_instance *inst, const char *name, const char *value) {
    long long n;
    if (!inst || !name || !value) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL argument");
    if (strcmp(name, "log") == 0) {
        if (strlen(value) >= sizeof inst->log) return fail(inst, AEROSTAB_ERR_BAD_VALUE, "log path too long");
        strcpy(inst->log, value);
        return AEROSTAB_OK;
    }
    if (strcmp(name, "range") == 0) {
        if (!parse_int(value, &n)) return fail(inst, AEROSTAB_ERR_BAD_VALUE, "range: '%s' is not an integer", value);
        if (n < 0 || n > 10) return fail(inst, AEROSTAB_ERR_BAD_VALUE, "range: %lld is out of range 0..10", n);
        inst->range = (int)n;
        return AEROSTAB_OK;
    }
    if (strcmp(name, "invert") == 0) {
        if (strcmp(value, "1") == 0 || strcmp(value, "true") == 0 || strcmp(value, "yes") == 0) inst->invert = 1;
        else if (strcmp(value, "0") == 0 || strcmp(value, "false") == 0 || strcmp(value, "no") == 0) inst->invert = 0;
        else return fail(inst, AEROSTAB_ERR_BAD_VALUE, "invert: '%s' is not a boolean", value);
        return AEROSTAB_OK;
    }
    if (strcmp(name, "fail_render_at") == 0) {
        if (!parse_int(value, &n) || n < -1)
            return fail(inst, AEROSTAB_ERR_BAD_VALUE, "fail_render_at: bad value '%s'", value);
        inst->fail_render_at = n;
        return AEROSTAB_OK;
    }
    return fail(inst, AEROSTAB_ERR_UNKNOWN_PARAM, "unknown parameter '%s'", name);
}

static aerostab_status fake_get_param(aerostab_instance *inst, const char *name, char *buf, size_t size) {
    char tmp[4200];
    if (!inst || !name || !buf) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL argument");
    if (strcmp(name, "log") == 0) snprintf(tmp, sizeof tmp, "%s", inst->log);
    else if (strcmp(name, "range") == 0) snprintf(tmp, sizeof tmp, "%d", inst->range);
    else if (strcmp(name, "invert") == 0) snprintf(tmp, sizeof tmp, "%d", inst->invert);
    else if (strcmp(name, "fail_render_at") == 0) snprintf(tmp, sizeof tmp, "%lld", inst->fail_render_at);
    else if (strcmp(name, "log_frames") == 0 && inst->rendering) snprintf(tmp, sizeof tmp, "%lld", inst->log_frames);
    /* made-up stage totals, 0.5 ms per frame, in the real plugin's form */
    else if (strcmp(name, "stage_times") == 0 && inst->rendering)
        snprintf(tmp, sizeof tmp, "frames=%lld fake_copy=%.1f", inst->rendered, 0.5 * (double)inst->rendered);
    else if (strcmp(name, "stage_times") == 0 && !inst->analyzing && inst->frames > 0)
        snprintf(tmp, sizeof tmp, "frames=%lld fake_look=%.1f", inst->frames, 0.5 * (double)inst->frames);
    else return fail(inst, AEROSTAB_ERR_UNKNOWN_PARAM, "unknown parameter '%s'", name);
    if (strlen(tmp) + 1 > size) return fail(inst, AEROSTAB_ERR_BAD_VALUE, "buffer too small");
    strcpy(buf, tmp);
    return AEROSTAB_OK;
}

/* Planar formats: chroma shifts and bytes per sample; 0 for anything else. */
static int planar_layout(int fmt, int *sx, int *sy, int *bytes) {
    *sx = *sy = 0;
    *bytes = 1;
    switch (fmt) {
    case AEROSTAB_PIX_YUV420P: *sx = *sy = 1; return 1;
    case AEROSTAB_PIX_YUV422P: *sx = 1; return 1;
    case AEROSTAB_PIX_YUV444P: return 1;
    case AEROSTAB_PIX_YUV420P10: *sx = *sy = 1; *bytes = 2; return 1;
    case AEROSTAB_PIX_YUV422P10: *sx = 1; *bytes = 2; return 1;
    case AEROSTAB_PIX_YUV444P10: *bytes = 2; return 1;
    default: return 0;
    }
}

static int32_t fake_supports_pixfmt(int32_t fmt) {
    int sx, sy, bytes;
    return fmt == AEROSTAB_PIX_BGR24 || planar_layout(fmt, &sx, &sy, &bytes);
}

static aerostab_status check_info(aerostab_instance *inst, const aerostab_stream_info *info) {
    int sx, sy, bytes;
    if (!info) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL stream info");
    if (info->width <= 0 || info->height <= 0 ||
        (info->pixfmt != AEROSTAB_PIX_BGR24 && !planar_layout(info->pixfmt, &sx, &sy, &bytes)))
        return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "bad stream geometry %dx%d fmt %d", info->width,
                    info->height, (int)info->pixfmt);
    inst->info = *info;
    return AEROSTAB_OK;
}

static aerostab_status check_frame(aerostab_instance *inst, const aerostab_frame *f, const char *what) {
    int sx, sy, bytes, i;
    if (f && f->pixfmt == inst->info.pixfmt && planar_layout(f->pixfmt, &sx, &sy, &bytes)) {
        if (f->width != inst->info.width || f->height != inst->info.height)
            return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "%s: frame %lld is %dx%d, stream is %dx%d", what,
                        (long long)f->index, f->width, f->height, inst->info.width, inst->info.height);
        for (i = 0; i < 3; ++i) {
            const int w = i ? (f->width + (1 << sx) - 1) >> sx : f->width;
            if (!f->planes[i] || f->plane_stride[i] < w * bytes)
                return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "%s: frame %lld plane %d is NULL or its stride %d short",
                            what, (long long)f->index, i, f->plane_stride[i]);
        }
        return AEROSTAB_OK;
    }
    if (!f || !f->data) return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "%s: NULL frame", what);
    if (f->width != inst->info.width || f->height != inst->info.height || f->pixfmt != AEROSTAB_PIX_BGR24 ||
        f->stride < f->width * 3)
        return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "%s: frame %lld is %dx%d stride %d, stream is %dx%d", what,
                    (long long)f->index, f->width, f->height, f->stride, inst->info.width, inst->info.height);
    return AEROSTAB_OK;
}

static aerostab_status fake_begin_analysis(aerostab_instance *inst, const aerostab_stream_info *info) {
    aerostab_status st;
    if (!inst) return fail(NULL, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL instance");
    if ((st = check_info(inst, info)) != AEROSTAB_OK) return st;
    inst->analyzing = 1;
    inst->frames = 0;
    return AEROSTAB_OK;
}

static aerostab_status fake_analyze_frame(aerostab_instance *inst, const aerostab_frame *f) {
    aerostab_status st;
    if (!inst) return fail(NULL, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL instance");
    if (!inst->analyzing) return fail(inst, AEROSTAB_ERR_STATE, "analyze_frame outside analysis");
    if ((st = check_frame(inst, f, "analyze_frame")) != AEROSTAB_OK) return st;
    if (f->index != inst->frames)
        return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "frame index %lld, expected %lld", (long long)f->index,
                    inst->frames);
    if (inst->frames == 0) inst->first_ts = f->timestamp;
    else if (f->timestamp <= inst->last_ts)
        return fail(inst, AEROSTAB_ERR_INVALID_ARGUMENT, "timestamp %g not after %g", f->timestamp, inst->last_ts);
    inst->last_ts = f->timestamp;
    inst->frames++;
    return AEROSTAB_OK;
}

static aerostab_status fake_end_analysis(aerostab_instance *inst) {
    FILE *fp;
    if (!inst) return fail(NULL, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL instance");
    if (!inst->analyzing) return fail(inst, AEROSTAB_ERR_STATE, "end_analysis without begin_analysis");
    inst->analyzing = 0;
    if (!inst->log[0]) return fail(inst, AEROSTAB_ERR_IO, "no log path set");
    fp = fopen(inst->log, "w");
    if (!fp) return fail(inst, AEROSTAB_ERR_IO, "cannot write log '%s': %s", inst->log, strerror(errno));
    fprintf(fp, "# fake aerostab log\nframes %lld\nsize %dx%d\nfps %d/%d\nexpected %lld\nfirst_ts %.6f\nlast_ts %.6f\n",
            inst->frames, inst->info.width, inst->info.height, inst->info.fps_num, inst->info.fps_den,
            (long long)inst->info.frame_count, inst->first_ts, inst->last_ts);
    fprintf(fp, "pixfmt %d\n", (int)inst->info.pixfmt);
    if (inst->info.pixfmt != AEROSTAB_PIX_BGR24)
        fprintf(fp, "range %d\nsiting %d\n", (int)inst->info.color_range, (int)inst->info.chroma_siting);
    if (ferror(fp) | fclose(fp)) { /* like the real plugin: no partial log is left */
        int err = errno;
        remove(inst->log);
        return fail(inst, AEROSTAB_ERR_IO, "cannot write log '%s': %s", inst->log, strerror(err));
    }
    return AEROSTAB_OK;
}

static aerostab_status fake_begin_render(aerostab_instance *inst, const aerostab_stream_info *info) {
    aerostab_status st;
    FILE *fp;
    char line[256];
    int w = 0, h = 0;
    if (!inst) return fail(NULL, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL instance");
    if ((st = check_info(inst, info)) != AEROSTAB_OK) return st;
    fp = fopen(inst->log, "r");
    if (!fp) return fail(inst, AEROSTAB_ERR_IO, "cannot read log '%s': %s", inst->log, strerror(errno));
    inst->log_frames = -1;
    while (fgets(line, sizeof line, fp)) {
        sscanf(line, "frames %lld", &inst->log_frames);
        sscanf(line, "size %dx%d", &w, &h);
    }
    fclose(fp);
    if (inst->log_frames < 0) return fail(inst, AEROSTAB_ERR_LOG, "log '%s' has no frame count", inst->log);
    if (w != info->width || h != info->height)
        return fail(inst, AEROSTAB_ERR_LOG, "log '%s' is for %dx%d, stream is %dx%d", inst->log, w, h, info->width,
                    info->height);
    inst->rendering = 1;
    inst->rendered = 0;
    return AEROSTAB_OK;
}

static aerostab_status fake_render_frame(aerostab_instance *inst, const aerostab_frame *in, aerostab_frame *out) {
    aerostab_status st;
    int y, x;
    if (!inst) return fail(NULL, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL instance");
    if (!inst->rendering) return fail(inst, AEROSTAB_ERR_STATE, "render_frame outside render");
    if ((st = check_frame(inst, in, "render_frame(in)")) != AEROSTAB_OK) return st;
    if ((st = check_frame(inst, out, "render_frame(out)")) != AEROSTAB_OK) return st;
    if (in->index == inst->fail_render_at)
        return fail(inst, AEROSTAB_ERR_INTERNAL, "failing at frame %lld as asked", (long long)in->index);
    if (in->index < 0 || in->index >= inst->log_frames)
        return fail(inst, AEROSTAB_ERR_LOG, "frame %lld is not in the log (%lld frames)", (long long)in->index,
                    inst->log_frames);
    {
        int sx, sy, bytes, i;
        if (planar_layout(in->pixfmt, &sx, &sy, &bytes)) {
            /* invert: the negative of the picture, Y' = Ymin + Ymax - Y, C' = 2 * Cmid - C */
            const int full = inst->info.color_range == AEROSTAB_RANGE_FULL, shift = bytes == 2 ? 2 : 0;
            for (i = 0; i < 3; ++i) {
                const int w = i ? (in->width + (1 << sx) - 1) >> sx : in->width;
                const int h = i ? (in->height + (1 << sy) - 1) >> sy : in->height;
                const int top = ((i ? 256 : full ? 255 : 251) << shift), max = (256 << shift) - 1;
                for (y = 0; y < h; ++y) {
                    const uint8_t *s = in->planes[i] + (size_t)y * (size_t)in->plane_stride[i];
                    uint8_t *d = (uint8_t *)out->planes[i] + (size_t)y * (size_t)out->plane_stride[i];
                    if (!inst->invert) {
                        memcpy(d, s, (size_t)w * (size_t)bytes);
                    } else if (bytes == 1) {
                        for (x = 0; x < w; ++x) {
                            const int v = top - s[x];
                            d[x] = (uint8_t)(v > max ? max : v < 0 ? 0 : v);
                        }
                    } else {
                        for (x = 0; x < w; ++x) {
                            uint16_t v;
                            int n;
                            memcpy(&v, s + 2 * x, 2);
                            n = top - v;
                            v = (uint16_t)(n > max ? max : n < 0 ? 0 : n);
                            memcpy(d + 2 * x, &v, 2);
                        }
                    }
                }
            }
            inst->rendered++;
            return AEROSTAB_OK;
        }
    }
    inst->rendered++;
    for (y = 0; y < in->height; ++y) {
        const uint8_t *s = in->data + (size_t)y * (size_t)in->stride;
        uint8_t *d = (uint8_t *)out->data + (size_t)y * (size_t)out->stride;
        if (inst->invert)
            for (x = 0; x < in->width * 3; ++x) d[x] = (uint8_t)(255 - s[x]);
        else
            memcpy(d, s, (size_t)in->width * 3);
    }
    return AEROSTAB_OK;
}

static aerostab_status fake_end_render(aerostab_instance *inst) {
    if (!inst) return fail(NULL, AEROSTAB_ERR_INVALID_ARGUMENT, "NULL instance");
    if (!inst->rendering) return fail(inst, AEROSTAB_ERR_STATE, "end_render without begin_render");
    inst->rendering = 0;
    return AEROSTAB_OK;
}

static const char *fake_last_error(const aerostab_instance *inst) { return inst ? inst->error : g_error; }

#ifndef FAKE_ABI_VERSION
#define FAKE_ABI_VERSION AEROSTAB_ABI_VERSION
#endif

static const aerostab_api g_api = {
    FAKE_ABI_VERSION,     sizeof(aerostab_api), fake_version,       fake_create,        fake_destroy,
    fake_param_count,     fake_param_info,      fake_set_param,     fake_get_param,     fake_begin_analysis,
    fake_analyze_frame,   fake_end_analysis,    fake_begin_render,  fake_render_frame,  fake_end_render,
    fake_last_error,
    NULL, /* get_objects: this plugin detects nothing (hosts must cope with a NULL optional member) */
    fake_supports_pixfmt,
    NULL, /* param_group: hosts list every parameter in one table */
    NULL, NULL, NULL, /* set_host_flags, find_frame, add_log_comment: not faked (optional members) */
    NULL, NULL, NULL, /* render_push, render_pull, render_mask: the host falls back to render_frame */
};

__attribute__((visibility("default"))) const aerostab_api *aerostab_get_api(uint32_t host_abi_version) {
#if defined(FAKE_RETURN_NULL)
    (void)host_abi_version;
    (void)g_api;
    return NULL;
#elif FAKE_ABI_VERSION != AEROSTAB_ABI_VERSION
    (void)host_abi_version;
    return &g_api; /* a plugin that does not check, so the host must */
#else
    return host_abi_version == AEROSTAB_ABI_VERSION ? &g_api : NULL;
#endif
}
