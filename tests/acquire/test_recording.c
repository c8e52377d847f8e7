/* Recordings: every container read back block by block; files written by
 * independent writers (scipy.io.wavfile, h5py); truncated and foreign
 * files rejected with clear messages. */
#include <unistd.h>

#include "acq_util.h"

#define NCH 3
#define NS 12345

static double sample_value(size_t t, size_t c) { return 0.9 * sin(0.001 * (double)(t + 1) * (double)(c + 1) + (double)c); }

static void fill(double *fr)
{
    for (size_t t = 0; t < NS; t++)
        for (size_t c = 0; c < NCH; c++)
            fr[t * NCH + c] = sample_value(t, c);
}

/* Reads a whole file in odd-sized blocks and returns the largest
 * difference from sample_value (after rounding through `round`). */
static double read_back(fbs_ctx *ctx, const char *path, const char *dataset, double tol_kind, double fs_want)
{
    fbs_recording *r = NULL;
    if (fbs_recording_open(ctx, path, dataset, &r)) {
        fprintf(stderr, "open %s: %s\n", path, fbs_ctx_message(ctx));
        return INFINITY;
    }
    double worst = 0;
    if (fbs_recording_n_channels(r) != NCH || fbs_recording_n_frames(r) != NS || fbs_recording_sample_rate(r) != fs_want)
        worst = INFINITY;
    double buf[1001 * NCH];
    size_t pos = 0, got;
    while (worst < INFINITY && fbs_recording_read(ctx, r, buf, 1001, &got) == FBS_OK && got) {
        for (size_t t = 0; t < got; t++)
            for (size_t c = 0; c < NCH; c++)
                worst = fmax(worst, fabs(buf[t * NCH + c] - sample_value(pos + t, c)));
        pos += got;
    }
    if (pos != NS)
        worst = INFINITY;
    /* rewinding gives the first frame again */
    if (fbs_recording_rewind(ctx, r) || fbs_recording_read(ctx, r, buf, 1, &got) || got != 1 ||
        fabs(buf[1] - sample_value(0, 1)) > tol_kind)
        worst = INFINITY;
    fbs_recording_close(r);
    return worst;
}

FBS_TEST(recording_formats_round_trip)
{
    fbs_ctx *ctx;
    REQUIRE(fbs_ctx_create(&ctx) == FBS_OK);
    double *fr = malloc(NS * NCH * sizeof *fr);
    fill(fr);
    static const struct {
        fbs_recording_kind kind;
        const char *name;
        double tol;
        int normalised;
    } cases[] = {{FBS_REC_WAV_FLOAT, "f.wav", 6e-8, 0},     {FBS_REC_WAV_PCM16, "p16.wav", 3.1e-5, 1},
                 {FBS_REC_WAV_PCM24, "p24.wav", 1.2e-7, 1}, {FBS_REC_WAV_PCM32, "p32.wav", 1e-9, 1},
                 {FBS_REC_FLAC24, "p24.flac", 1.2e-7, 1},   {FBS_REC_W64_FLOAT, "f.w64", 6e-8, 0},
                 {FBS_REC_RF64_FLOAT, "f.rf64", 6e-8, 0},   {FBS_REC_HDF5_FLOAT32, "f32.h5", 6e-8, 0},
                 {FBS_REC_HDF5_FLOAT64, "f64.h5", 0.0, 0}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *p = acq_path(cases[i].name);
        REQUIRE_OK(ctx, acq_write_rec(ctx, p, cases[i].kind, 4096, NCH, fr, NS));
        double worst = read_back(ctx, p, NULL, cases[i].tol, 4096);
        CHECK(worst <= cases[i].tol);
        if (worst > cases[i].tol)
            fprintf(stderr, "%s: worst difference %g > %g\n", cases[i].name, worst, cases[i].tol);
        fbs_recording *r = NULL;
        REQUIRE_OK(ctx, fbs_recording_open(ctx, p, NULL, &r));
        CHECK_INT_EQ(fbs_recording_normalised(r), cases[i].normalised);
        fbs_recording_close(r);
        unlink(p);
    }
    free(fr);
    fbs_ctx_destroy(ctx);
}

FBS_TEST(recording_reads_files_of_independent_writers)
{
    /* scipy.io.wavfile writes int16 PCM and float32 WAV; h5py writes the
     * /channels layout (creation order tracked, names chosen so that name
     * order differs), a /samples file and a foreign layout for --dataset. */
    fbs_ctx *ctx;
    REQUIRE(fbs_ctx_create(&ctx) == FBS_OK);
    const char *script = acq_path("writers.py");
    REQUIRE(acq_write_text(script,
        "import sys, numpy as np, h5py\n"
        "from scipy.io import wavfile\n"
        "d = sys.argv[1]\n"
        "t = np.arange(12345)[:, None]; c = np.arange(3)[None, :]\n"
        "x = 0.9 * np.sin(0.001 * (t + 1) * (c + 1) + c)\n"
        "wavfile.write(d + 'sp16.wav', 4096, np.round(x * 32768).astype(np.int16))\n"
        "wavfile.write(d + 'spf.wav', 4096, x.astype(np.float32))\n"
        "with h5py.File(d + 'chan.h5', 'w', track_order=True) as f:\n"
        "    f.attrs['format'] = 'fbs-recording'; f.attrs['format_version'] = 1\n"
        "    g = f.create_group('channels', track_order=True)\n"
        "    for k, name in enumerate(['z_force', 'b_seat', 'a_frame']):\n"
        "        ds = g.create_dataset(name, data=x[:, k]); ds.attrs['sample_rate'] = 4096.0\n"
        "        ds.attrs['units'] = ['N', 'm/s^2', 'g'][k]\n"
        "with h5py.File(d + 'samp.h5', 'w') as f:\n"
        "    f.attrs['format'] = 'fbs-recording'; f.attrs['format_version'] = 1\n"
        "    ds = f.create_dataset('samples', data=x.astype(np.float32)); ds.attrs['sample_rate'] = 4096.0\n"
        "with h5py.File(d + 'other.h5', 'w') as f:\n"
        "    ds = f.create_dataset('daq/run1/data', data=x); ds.attrs['sample_rate'] = 4096.0\n"
        "    f.create_dataset('daq/nofs', data=x)\n") == 0);
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s %s %s/acq_", FBS_PYTHON, script, FBS_BINARY_DIR);
    REQUIRE(system(cmd) == 0);
    CHECK(read_back(ctx, acq_path("sp16.wav"), NULL, 3.1e-5, 4096) <= 3.1e-5);
    CHECK(read_back(ctx, acq_path("spf.wav"), NULL, 6e-8, 4096) <= 6e-8);
    CHECK(read_back(ctx, acq_path("chan.h5"), NULL, 1e-14, 4096) <= 1e-14); /* numpy and libm sin may differ in the last bit */
    CHECK(read_back(ctx, acq_path("samp.h5"), NULL, 6e-8, 4096) <= 6e-8);
    CHECK(read_back(ctx, acq_path("other.h5"), "/daq/run1/data", 1e-14, 4096) <= 1e-14);
    fbs_recording *r = NULL;
    REQUIRE_OK(ctx, fbs_recording_open(ctx, acq_path("chan.h5"), NULL, &r));
    CHECK_STR_EQ(fbs_recording_units(r, 0), "N");
    CHECK_STR_EQ(fbs_recording_units(r, 2), "g");
    fbs_recording_close(r);
    /* a foreign layout without --dataset, a dataset without sample_rate */
    CHECK_INT_EQ(fbs_recording_open(ctx, acq_path("other.h5"), NULL, &r), FBS_ERR_FORMAT);
    CHECK(strstr(fbs_ctx_message(ctx), "--dataset") != NULL);
    CHECK_INT_EQ(fbs_recording_open(ctx, acq_path("other.h5"), "/daq/nofs", &r), FBS_ERR_FORMAT);
    CHECK(strstr(fbs_ctx_message(ctx), "sample_rate") != NULL);
    CHECK_INT_EQ(fbs_recording_open(ctx, acq_path("other.h5"), "/daq/missing", &r), FBS_ERR_NOTFOUND);
    CHECK_INT_EQ(fbs_recording_open(ctx, acq_path("sp16.wav"), "/x", &r), FBS_ERR_ARG);
    fbs_ctx_destroy(ctx);
}

FBS_TEST(recording_rejects_truncated_and_foreign_files)
{
    fbs_ctx *ctx;
    REQUIRE(fbs_ctx_create(&ctx) == FBS_OK);
    double *fr = malloc(NS * NCH * sizeof *fr);
    fill(fr);
    const char *p = acq_path("trunc.wav");
    REQUIRE_OK(ctx, acq_write_rec(ctx, p, FBS_REC_WAV_PCM24, 4096, NCH, fr, NS));
    FILE *fp = fopen(p, "rb");
    REQUIRE(fp);
    fseek(fp, 0, SEEK_END);
    long size = ftell(fp);
    fclose(fp);
    REQUIRE(truncate(p, size - 3000) == 0);
    fbs_recording *r = NULL;
    CHECK_INT_EQ(fbs_recording_open(ctx, p, NULL, &r), FBS_ERR_FORMAT);
    CHECK(strstr(fbs_ctx_message(ctx), "truncated") != NULL);
    CHECK(strstr(fbs_ctx_message(ctx), "trunc.wav") != NULL);
    /* a truncated FLAC stream fails while reading */
    const char *pf = acq_path("trunc.flac");
    REQUIRE_OK(ctx, acq_write_rec(ctx, pf, FBS_REC_FLAC24, 4096, NCH, fr, NS));
    fp = fopen(pf, "rb");
    fseek(fp, 0, SEEK_END);
    size = ftell(fp);
    fclose(fp);
    REQUIRE(truncate(pf, size / 2) == 0);
    fbs_status st = fbs_recording_open(ctx, pf, NULL, &r);
    if (st == FBS_OK) {
        double buf[4096 * NCH];
        size_t got = 1;
        while (got && (st = fbs_recording_read(ctx, r, buf, 4096, &got)) == FBS_OK) {
        }
        fbs_recording_close(r);
    }
    CHECK_INT_EQ(st, FBS_ERR_FORMAT);
    const char *pt = acq_path("text.wav");
    REQUIRE(acq_write_text(pt, "this is not audio\n") == 0);
    CHECK_INT_EQ(fbs_recording_open(ctx, pt, NULL, &r), FBS_ERR_FORMAT);
    CHECK(strstr(fbs_ctx_message(ctx), "text.wav") != NULL);
    CHECK_INT_EQ(fbs_recording_open(ctx, acq_path("missing.wav"), NULL, &r), FBS_ERR_NOTFOUND);
    /* a well-formed file of no frames (WAV and HDF5 alike) */
    const char *pe = acq_path("empty.wav"), *pe5 = acq_path("empty.h5");
    REQUIRE_OK(ctx, acq_write_rec(ctx, pe, FBS_REC_WAV_FLOAT, 4096, NCH, fr, 0));
    REQUIRE_OK(ctx, acq_write_rec(ctx, pe5, FBS_REC_HDF5_FLOAT64, 4096, NCH, fr, 0));
    CHECK_INT_EQ(fbs_recording_open(ctx, pe, NULL, &r), FBS_ERR_FORMAT);
    CHECK(strstr(fbs_ctx_message(ctx), "empty.wav: the recording holds no samples") != NULL);
    CHECK_INT_EQ(fbs_recording_open(ctx, pe5, NULL, &r), FBS_ERR_FORMAT);
    CHECK(strstr(fbs_ctx_message(ctx), "holds no samples") != NULL);
    CHECK(r == NULL);
    /* a failed writer leaves nothing behind */
    fbs_recording_writer *w = NULL;
    const char *pa = acq_path("aborted.wav");
    unlink(pa);
    REQUIRE_OK(ctx, fbs_recording_writer_create(ctx, pa, FBS_REC_WAV_FLOAT, 100, 1, &w));
    REQUIRE_OK(ctx, fbs_recording_writer_write(ctx, w, fr, 10));
    fbs_recording_writer_abort(w);
    CHECK(access(pa, F_OK) != 0);
    free(fr);
    fbs_ctx_destroy(ctx);
}
