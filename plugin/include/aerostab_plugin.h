/*
 * aerostab_plugin.h — the C ABI of the aerostab frame-filter plugin.
 *
 * A host includes this header only (C99, no C++), dlopen()s aerostab.so,
 * looks up AEROSTAB_ENTRY_SYMBOL and calls it with the ABI version it was
 * built against. The plugin returns its function table, or NULL when the
 * versions differ.
 *
 * Workflow (two passes, like Deshaker in VirtualDub):
 *   create -> set_param... -> begin_analysis -> analyze_frame (every frame,
 *   in order) -> end_analysis (writes the log named by parameter "log")
 *   -> begin_render (reads the log) -> render_frame (any frame, by index)
 *   -> end_render -> destroy. (Or, in pass 2, render_push for every frame
 *   in order, then render_pull until it produces nothing: the queued render
 *   border=fill uses to fill from later frames; appended, see below.)
 * Pass 2 may run in a later process: only the log connects the passes.
 * The log also records each frame's timestamp and a fingerprint of its
 * pixels: render_frame refuses frames that do not look like the analysed
 * ones (a log of another clip), and a host that knows times but not indices
 * (frei0r) finds frames with find_frame. See docs/frei0r.md.
 *
 * Every function that can fail returns an aerostab_status; on failure
 * last_error() describes it. No C++ exception crosses this boundary.
 *
 * Strings the plugin returns: version_string() and the strings of
 * param_info() are static (valid while the plugin stays loaded);
 * last_error(inst) is valid until the next call on inst or its destroy
 * (last_error(NULL): until the next failing call without an instance in
 * the same thread). Copy them to keep them longer. get_param() copies into
 * the caller's buffer.
 *
 * Threads: one instance must be used by one thread at a time; different
 * instances are independent and may run in different threads at once.
 *
 * Moving objects (parameter "detect"): with detect=integrated pass 1 detects
 * and tracks moving objects from its own keypoints and writes the tracks into
 * the log; with detect=after pass 2 runs the same detector on the frames it
 * renders (frames 0, 1, 2, ... in order). get_objects() hands them out; it is
 * at the END of the function table (see "Extending the table" below).
 *
 * Pixel formats: packed BGR24/RGBA32 (data, stride), and planar YUV
 * (planes, plane_stride; appended after the first release): a host that
 * decodes YUV video can hand its decoder's planes over as they are and
 * encode what comes back, with no colour conversion either way. Ask
 * supports_pixfmt() first (an older plugin has no planar formats). See
 * "Planar frames" below for the plane geometry, range and chroma siting.
 *
 * Extending the table: functions are only ever appended, and struct_size
 * says how many the plugin has. A host reads a member only when
 *   api->struct_size >= offsetof(aerostab_api, member) + sizeof(api->member)
 * and the pointer is not NULL; AEROSTAB_API_HAS(api, member) tests exactly
 * that. AEROSTAB_ABI_VERSION stays 1 while the table only grows.
 *
 * Extending the structs: aerostab_stream_info and aerostab_frame grow the
 * same way, members appended at the end, with a struct_size the host sets
 * to sizeof. struct_size itself came late (after the planar members), so
 * the plugin reads it only from a host that announced it with
 * set_host_flags(inst, AEROSTAB_HOST_SIZED_STRUCTS); from such a host it
 * reads a member only when struct_size covers it, and takes the default
 * (0) otherwise. Without the announcement (hosts built before) the structs
 * are read as they were: the planar members only for planar formats.
 *
 * Fixed-size fields: the structs hold int32_t where an enum is meant (the
 * enums below list the values), so their layout never depends on how a
 * compiler sizes an enum, and a value the plugin does not know is an
 * error, not undefined behaviour.
 */
#ifndef AEROSTAB_PLUGIN_H
#define AEROSTAB_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bumped on any incompatible change of the structs or the table below. */
#define AEROSTAB_ABI_VERSION 1u
#define AEROSTAB_ENTRY_SYMBOL "aerostab_get_api"

typedef enum aerostab_status {
    AEROSTAB_OK = 0,
    AEROSTAB_ERR_INVALID_ARGUMENT = 1, /* NULL pointer, bad geometry, bad frame */
    AEROSTAB_ERR_STATE = 2,            /* call out of order */
    AEROSTAB_ERR_UNKNOWN_PARAM = 3,
    AEROSTAB_ERR_BAD_VALUE = 4,        /* unparsable or out of range */
    AEROSTAB_ERR_IO = 5,               /* log cannot be read or written */
    AEROSTAB_ERR_LOG = 6,              /* log damaged or from another clip */
    AEROSTAB_ERR_INTERNAL = 7,
    /* ---- appended ---- */
    AEROSTAB_ERR_WRONG_FRAME = 8       /* render_frame: the frame does not look like the one
                                          analysed at its index (its fingerprint in the log) */
} aerostab_status;

typedef enum aerostab_pixfmt {
    AEROSTAB_PIX_BGR24 = 1,  /* packed: 3 bytes per pixel, B G R */
    AEROSTAB_PIX_RGBA32 = 2, /* packed: 4 bytes per pixel, R G B A (alpha kept) */
    /* ---- appended: planar Y, Cb (U), Cr (V), see "Planar frames" ---- */
    AEROSTAB_PIX_YUV420P = 3,   /* 8-bit, chroma halved both ways (FFmpeg yuv420p, yuvj420p) */
    AEROSTAB_PIX_YUV422P = 4,   /* 8-bit, chroma halved horizontally (yuv422p, yuvj422p) */
    AEROSTAB_PIX_YUV444P = 5,   /* 8-bit, chroma at full resolution (yuv444p, yuvj444p) */
    AEROSTAB_PIX_YUV420P10 = 6, /* 10-bit in 16-bit little-endian samples 0..1023 (yuv420p10le) */
    AEROSTAB_PIX_YUV422P10 = 7, /* as above, 4:2:2 (yuv422p10le) */
    AEROSTAB_PIX_YUV444P10 = 8  /* as above, 4:4:4 (yuv444p10le) */
} aerostab_pixfmt;

/*
 * Planar frames (AEROSTAB_PIX_YUV*): planes[0] is Y (width x height samples),
 * planes[1] Cb and planes[2] Cr, each of ceil(width / sx) x ceil(height / sy)
 * samples (rounded up, as FFmpeg does: odd sizes keep their last column and
 * row), sx = 2 for 4:2:0 and 4:2:2 else 1, sy = 2 for 4:2:0 else 1.
 * plane_stride[i] is the byte distance between rows of plane i (>= its
 * width times 1 or 2 bytes, even for 10-bit, whose planes must be 2-byte
 * aligned). 10-bit samples are uint16_t in the machine's (little-endian)
 * order holding 0..1023. `data` and `stride` are not read for these formats.
 * The plugin warps each plane as it is, with no colour conversion, so the
 * matrix (BT.601/709/2020), primaries and transfer do not matter to it and
 * the host carries them from input to output itself. Two things do matter,
 * given in the stream info: the range (what "black" is in the borders:
 * limited Y=16, Cb=Cr=128; full Y=0, Cb=Cr=128; times 4 for 10-bit) and
 * where the subsampled chroma samples sit on the luma grid, which decides
 * how a rotation or zoom maps into the chroma plane.
 */
typedef enum aerostab_color_range {
    AEROSTAB_RANGE_LIMITED = 0, /* "TV"/MPEG range, Y 16..235: the default */
    AEROSTAB_RANGE_FULL = 1     /* "PC"/JPEG range, Y 0..255 (yuvj*) */
} aerostab_color_range;

/* Siting of 2x subsampled chroma samples (ITU-T H.273 chroma_sample_loc_type,
 * FFmpeg's AVChromaLocation minus one). */
typedef enum aerostab_chroma_siting {
    AEROSTAB_CHROMA_LEFT = 0,        /* on even luma columns, vertically between rows: MPEG-2/H.264/HEVC default */
    AEROSTAB_CHROMA_CENTER = 1,      /* between columns and rows: JPEG, MPEG-1 */
    AEROSTAB_CHROMA_TOPLEFT = 2,     /* on even columns and rows */
    AEROSTAB_CHROMA_TOP = 3,         /* between columns, on even rows */
    AEROSTAB_CHROMA_BOTTOMLEFT = 4,  /* on even columns, on odd rows */
    AEROSTAB_CHROMA_BOTTOM = 5       /* between columns, on odd rows */
} aerostab_chroma_siting;

typedef enum aerostab_param_type {
    AEROSTAB_PARAM_INT = 1,
    AEROSTAB_PARAM_DOUBLE = 2,
    AEROSTAB_PARAM_BOOL = 3,   /* "0"/"1", "true"/"false", "yes"/"no" */
    AEROSTAB_PARAM_ENUM = 4,   /* one of the '|'-separated choices */
    AEROSTAB_PARAM_STRING = 5
} aerostab_param_type;

typedef struct aerostab_param_info {
    const char *name;
    int32_t type;              /* aerostab_param_type */
    const char *default_value; /* as text, the form set_param accepts */
    double min_value;          /* INT/DOUBLE only */
    double max_value;          /* INT/DOUBLE only */
    const char *choices;       /* ENUM only: "a|b|c"; NULL otherwise */
    const char *help;          /* one line */
} aerostab_param_info;

/* How the timestamps of a pass count (aerostab_stream_info.times). */
typedef enum aerostab_times {
    AEROSTAB_TIMES_HOST = 0,   /* the host's time of each frame, in its own unit (aerohost: seconds
                                  from the first frame; frei0r hosts: ms or s, see docs/frei0r.md) */
    AEROSTAB_TIMES_COUNTED = 1 /* the host has no times: timestamp is the frame's arrival number */
} aerostab_times;

/* Geometry of the stream a pass runs over. */
typedef struct aerostab_stream_info {
    int32_t width;
    int32_t height;
    int32_t pixfmt;      /* aerostab_pixfmt */
    int32_t fps_num;     /* nominal frame rate, fps_num/fps_den; 0/0 if unknown */
    int32_t fps_den;
    int64_t frame_count; /* expected number of frames, or -1 if unknown */
    /* ---- appended; read by the plugin ONLY when pixfmt is planar (a host of
     * the first release, which sends packed formats only, has no such members) ---- */
    int32_t color_range;   /* aerostab_color_range; 0 = limited */
    int32_t chroma_siting; /* aerostab_chroma_siting; 0 = left (ignored for 4:4:4) */
    /* ---- appended; read ONLY from a host that set AEROSTAB_HOST_SIZED_STRUCTS,
     * and each member only when struct_size covers it ---- */
    uint32_t struct_size;  /* sizeof(aerostab_stream_info) of the host */
    int32_t times;         /* begin_analysis: aerostab_times, recorded in the log (0 = host) */
} aerostab_stream_info;

/* One frame. The plugin never keeps the pointers. The pixels are const: the
 * plugin only reads a frame it is given, except render_frame's `out`, whose
 * pixels it writes (they must point to writable memory). */
typedef struct aerostab_frame {
    int32_t width;
    int32_t height;
    int32_t stride;        /* packed formats: bytes from one row to the next, >= width*bpp */
    int32_t pixfmt;        /* aerostab_pixfmt */
    const uint8_t *data;   /* packed formats: the pixels; not read for planar formats */
    int64_t index;         /* 0-based position in the clip: frames are keyed by this */
    double timestamp;      /* the host's time of the frame (see aerostab_times): analyze_frame
                              records it in the log, find_frame looks frames up by it */
    /* ---- appended; read by the plugin ONLY when pixfmt is planar (a host of
     * the first release never sends those, so its shorter struct is safe) ---- */
    const uint8_t *planes[3]; /* Y, Cb, Cr (see "Planar frames") */
    int32_t plane_stride[3];  /* bytes from one row of a plane to the next */
    /* ---- appended; read ONLY from a host that set AEROSTAB_HOST_SIZED_STRUCTS ---- */
    uint32_t struct_size;     /* sizeof(aerostab_frame) of the host */
} aerostab_frame;

/* One tracked moving object in one frame (get_objects). */
typedef enum aerostab_object_state {
    AEROSTAB_OBJECT_MEASURED = 1, /* a detection was associated in this frame */
    AEROSTAB_OBJECT_PREDICTED = 2 /* the track coasted on its prediction between measured frames */
} aerostab_object_state;

typedef enum aerostab_coords {
    AEROSTAB_COORDS_INPUT = 0,     /* pixels of the input frame */
    AEROSTAB_COORDS_STABILIZED = 1 /* pixels of the rendered (stabilized) frame */
} aerostab_coords;

typedef struct aerostab_object {
    int64_t frame;      /* 0-based frame index */
    int32_t track_id;   /* >= 1; one object keeps its id; ids are never reused within a clip */
    int32_t state;      /* aerostab_object_state */
    double x, y, w, h;  /* box: top-left corner and size in pixels; pixel i spans [i, i+1) */
    double confidence;  /* 0..1 */
} aerostab_object;

typedef struct aerostab_instance aerostab_instance;

typedef struct aerostab_api {
    uint32_t abi_version; /* == AEROSTAB_ABI_VERSION */
    uint32_t struct_size; /* sizeof(aerostab_api) of the plugin */

    const char *(*version_string)(void);

    /* Returns NULL only when out of memory. */
    aerostab_instance *(*create)(void);
    void (*destroy)(aerostab_instance *inst);

    /* Parameter table: indices 0 .. param_count()-1. */
    int (*param_count)(void);
    aerostab_status (*param_info)(int index, aerostab_param_info *out);
    aerostab_status (*set_param)(aerostab_instance *inst, const char *name, const char *value);
    /* Writes the current value as text, NUL-terminated; ERR_BAD_VALUE if buf is too small.
     * The read-only name "analysis_summary" gives, after end_analysis, one line on what
     * pass 1 found (frames without an estimate and why, scene cuts, tracks).
     * The read-only name "log_frames" gives, after end_analysis or begin_render, the
     * number of frames in the log (pass 2 on its own: how many frames the host must
     * meet; begin_render checks info->frame_count against it unless that is -1).
     * After begin_render, the read-only "log_times" gives how the log's times count:
     * "host", "counted" (aerostab_times) or "unknown" (a log written before they were
     * recorded), and "log_fingerprints" "1" when render_frame checks the frames against
     * the log's fingerprints (see render_frame), else "0" (an older log, or one made
     * from frames of the other kind). */
    aerostab_status (*get_param)(aerostab_instance *inst, const char *name, char *buf, size_t buf_size);

    /* Pass 1. */
    aerostab_status (*begin_analysis)(aerostab_instance *inst, const aerostab_stream_info *info);
    aerostab_status (*analyze_frame)(aerostab_instance *inst, const aerostab_frame *frame);
    aerostab_status (*end_analysis)(aerostab_instance *inst); /* smooths nothing; writes the log */

    /* Pass 2. begin_render reads the log and plans the whole path. */
    aerostab_status (*begin_render)(aerostab_instance *inst, const aerostab_stream_info *info);
    /* in and out have the stream's geometry and may not overlap; out->data (or, planar,
     * every out->planes[i]) is filled. With draw_tracks, planar frames get the boxes in
     * Y, Cb and Cr (a red of BT.601 values: with a BT.709 or BT.2020 matrix it shows as
     * a slightly different red).
     * Stale logs: when the log has frame fingerprints (pass 1 of this version writes
     * them) made from frames of the same kind (packed RGB, or planar Y), `in` is
     * compared with the fingerprint of its index. A frame that differs by more than
     * 4 levels on average is not rendered: out gets the input unchanged and the call
     * returns ERR_WRONG_FRAME. If that happens on the first frame checked, the log is
     * taken as another clip's and every later render_frame of the pass fails the
     * same way; after a frame has matched, only the frame that differs fails. */
    aerostab_status (*render_frame)(aerostab_instance *inst, const aerostab_frame *in, aerostab_frame *out);
    aerostab_status (*end_render)(aerostab_instance *inst);

    /* Message of the last failed call on inst (or of create/param_info when inst is NULL). Never NULL. */
    const char *(*last_error)(const aerostab_instance *inst);

    /* ---- appended after the first release; test with AEROSTAB_API_HAS ---- */

    /* The moving objects of frame `frame`: confirmed tracks only, sorted by
     * track_id, boxes in `coords` (aerostab_coords). *count gets how many
     * there are; up to `capacity` are copied to `out` (out may be NULL when
     * capacity is 0, to ask for the count). Returns ERR_BAD_VALUE ("buffer
     * too small", *count set) when capacity < *count and out != NULL.
     * Available with detect=integrated after end_analysis or begin_render
     * (the tracks come from the log: a log without detection has none), and
     * with detect=after once pass 2 has rendered the frames: the first call
     * after the last render_frame ends the detection (call it after the
     * render loop, before or after end_render). ERR_STATE during pass 1, or
     * when detection did not run; ERR_INVALID_ARGUMENT for a frame outside
     * the clip or unknown coords. Stabilized coordinates need the render
     * plan: from begin_render, or made from the log and the current
     * parameters. */
    aerostab_status (*get_objects)(aerostab_instance *inst, int64_t frame, int32_t coords, aerostab_object *out,
                                   size_t capacity, size_t *count);

    /* Nonzero when begin_analysis/begin_render accept `pixfmt` (an aerostab_pixfmt
     * value). Without this member a plugin takes BGR24 and RGBA32 only. */
    int32_t (*supports_pixfmt)(int32_t pixfmt);
    /* The group of parameter `index` (as for param_info): "common" for the few
     * settings most people touch, else where it belongs ("analysis", "motion",
     * "objects", "tracks", "render", "output"); NULL for a bad index. The
     * string is static (valid while the plugin is loaded). Hosts list
     * parameters by it; without this member, list them all. */
    const char *(*param_group)(int index);

    /* What the host is, said once after create (flags: AEROSTAB_HOST_*; unknown
     * bits are ERR_BAD_VALUE). See "Extending the structs" above. */
    aerostab_status (*set_host_flags)(aerostab_instance *inst, uint32_t flags);

    /* Pass 2, for hosts that know a frame's time but not its index (frei0r): the
     * index of the log frame whose recorded time (its timestamp in pass 1) is
     * nearest to `time`. ERR_INVALID_ARGUMENT when `time` lies more than half a
     * frame interval (the median step of the log's times) before its first or after
     * its last frame; ERR_LOG when the log cannot be searched by time (no frames,
     * or times that do not increase); ERR_STATE outside begin_render/end_render. */
    aerostab_status (*find_frame)(aerostab_instance *inst, double time, int64_t *index);

    /* Pass 1: a line of text (no newline) end_analysis writes into the log as a
     * comment ("# " + text), for a person reading it: how the host fed the frames.
     * Comments are never read back. ERR_STATE outside begin_analysis/end_analysis. */
    aerostab_status (*add_log_comment)(aerostab_instance *inst, const char *text);

    /* Pass 2, queued (border=fill fills a frame's border from later frames too,
     * so its output lags its input; see docs/border_fill.md). Instead of
     * render_frame, a host pushes the frames in order (indices n, n+1, ...) with
     * render_push; each call may render one earlier frame into `out`: then
     * *produced is 1 and out->index and out->timestamp are set to that frame's
     * (frames come out in order, each exactly once). After the last push,
     * render_pull renders the frames still held, one a call, until *produced is
     * 0. `out` is written only when *produced is 1; its pixel pointers must be
     * valid at every call. The read-only parameter "render_delay" says how many
     * frames the output lags (fill_window with border=fill, else 0: every push
     * then produces its own frame). A frame whose fingerprint does not match is
     * refused as by render_frame (ERR_WRONG_FRAME, nothing queued). Within one
     * pass a host uses either render_frame or render_push/render_pull
     * (ERR_STATE otherwise); with render_frame, border=fill fills from earlier
     * frames only (those rendered before, within fill_window). */
    aerostab_status (*render_push)(aerostab_instance *inst, const aerostab_frame *in, aerostab_frame *out,
                                   int32_t *produced);
    aerostab_status (*render_pull)(aerostab_instance *inst, aerostab_frame *out, int32_t *produced);

    /* The validity mask of the frame rendered last (by render_frame, render_push
     * or render_pull; `frame` must be its index, else ERR_STATE): width x height
     * bytes, rows `stride` bytes apart, each AEROSTAB_MASK_* below: the pixel
     * shows the frame's own input, a border filled from other frames
     * (border=fill), or nothing of any frame (black, replicated or extrapolated
     * paint). Cheap with border=fill (the fill makes it); other borders compute
     * it on this call. */
    aerostab_status (*render_mask)(aerostab_instance *inst, int64_t frame, uint8_t *mask, int32_t stride);
} aerostab_api;

/* Values of render_mask's pixels. */
#define AEROSTAB_MASK_EMPTY 0u
#define AEROSTAB_MASK_FILLED 1u
#define AEROSTAB_MASK_CURRENT 2u

/* set_host_flags: every aerostab_stream_info and aerostab_frame this host
 * passes has struct_size set. */
#define AEROSTAB_HOST_SIZED_STRUCTS 1u

/* Nonzero when the plugin's table has `member` and it is not NULL. */
#define AEROSTAB_API_HAS(api, member)                                                                          \
    ((api)->struct_size >= offsetof(aerostab_api, member) + sizeof((api)->member) && (api)->member != NULL)

typedef const aerostab_api *(*aerostab_get_api_fn)(uint32_t host_abi_version);

/* The one exported symbol. Returns NULL when host_abi_version != AEROSTAB_ABI_VERSION. */
const aerostab_api *aerostab_get_api(uint32_t host_abi_version);

#ifdef __cplusplus
}
#endif

#endif /* AEROSTAB_PLUGIN_H */
