/*
 * Copyright 2026 The symlabel_ros Authors
 * SPDX-License-Identifier: Apache-2.0
 *
 * The sequential GRU loops of a forecast (inference.py), compiled.
 *
 * A forecast is about 220 dependent GRU steps on 1 to 8 persons; in numpy each step is
 * about 15 calls of a microsecond or more, which is most of the time. Here a whole loop
 * is one call from Python (ctypes, gru_loops.py). The math is nn.GRU's, gate order
 * r, z, n, on row-major float32 arrays; inference.py keeps the same loops in numpy,
 * and the tests hold the two (and torch) to float32 rounding.
 *
 * Weights are [in, 3h] (input-major): a product walks them in blocks of columns (24
 * from four persons on, 64 for one person, else 32), adding each row's slice into
 * accumulators held in registers for up to four persons at once (one person's eight
 * accumulators keep the FMA units busier than four), every person's pass over a block
 * before the next block (its weights stay in the L1 cache: 4 and 8 persons 25 % faster
 * than one pass over all columns per pair of persons). Each sum keeps its order, so no
 * -ffast-math is needed and the results do not depend on the blocking.
 */

#include <string.h>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
/* AVX2 and FMA where the CPU has them (chosen at load time), SSE2 otherwise. */
#define VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define VECTOR_CLONES
#endif

/* Eight floats: GCC and Clang vector extensions, SIMD on any target without intrinsics. */
typedef float v8 __attribute__((vector_size(32)));

static inline v8 load8(const float *p)
{
    v8 v;
    memcpy(&v, p, sizeof(v));
    return v;
}

static inline void store8(float *p, v8 v)
{
    memcpy(p, &v, sizeof(v));
}

/*
 * out[b, j0:j0 + 8 * n] += x[b, :] @ w[:, j0:j0 + 8 * n] for persons b0 <= b < b0 + nb
 * (nb * n <= 12, nb <= 4, n <= 8): nb * n accumulators in registers, one load of each weight
 * row slice for all nb persons. Inlined, so that n and nb are constants.
 */
static inline __attribute__((always_inline)) void add_block(
    int n, int nb, int b0, int in, int width, int j0, const float *x, const float *w,
    float *out)
{
    v8 acc[4][8];
    for (int b = 0; b < nb; b++) {
        for (int v = 0; v < n; v++) {
            acc[b][v] = load8(out + (long)(b0 + b) * width + j0 + 8 * v);
        }
    }
    for (int i = 0; i < in; i++) {
        const float *row = w + (long)i * width + j0;
        for (int b = 0; b < nb; b++) {
            const float s = x[(long)(b0 + b) * in + i];
            for (int v = 0; v < n; v++) {
                acc[b][v] += s * load8(row + 8 * v);
            }
        }
    }
    for (int b = 0; b < nb; b++) {
        for (int v = 0; v < n; v++) {
            store8(out + (long)(b0 + b) * width + j0 + 8 * v, acc[b][v]);
        }
    }
}

/*
 * The columns of one block, width 8 * n, for every person: groups of `group` persons
 * (the last group smaller), so that the block's weights are read from memory once and
 * then from the L1 cache.
 */
static inline __attribute__((always_inline)) void add_column_block(
    int n, int group, int batch, int in, int width, int j0, const float *x, const float *w,
    float *out)
{
    int b0 = 0;
    for (; b0 + group <= batch; b0 += group) {
        add_block(n, group, b0, in, width, j0, x, w, out);
    }
    for (; b0 + 2 <= batch; b0 += 2) {
        add_block(n, 2, b0, in, width, j0, x, w, out);
    }
    if (b0 < batch) {
        add_block(n, 1, b0, in, width, j0, x, w, out);
    }
}

/*
 * out[b, :] += x[b, :] @ w for b < batch; x [batch, in], w [in, width]. Four persons
 * and 24 columns a block from four persons on (12 accumulators), one person 64, else
 * two and 32.
 */
VECTOR_CLONES
static void add_product(int batch, int in, int width, const float *x, const float *w,
                        float *out)
{
    int j0 = 0;
    if (batch >= 4) {
        for (; j0 + 24 <= width; j0 += 24) {
            add_column_block(3, 4, batch, in, width, j0, x, w, out);
        }
    } else {
        for (; batch == 1 && j0 + 64 <= width; j0 += 64) {
            add_column_block(8, 1, batch, in, width, j0, x, w, out);
        }
        for (; j0 + 32 <= width; j0 += 32) {
            add_column_block(4, 2, batch, in, width, j0, x, w, out);
        }
    }
    for (; j0 + 8 <= width; j0 += 8) {
        add_column_block(1, 2, batch, in, width, j0, x, w, out);
    }
    for (int b = 0; b < batch; b++) {  /* the last width % 8 columns */
        for (int i = 0; i < in; i++) {
            for (int j = j0; j < width; j++) {
                out[(long)b * width + j] += x[(long)b * in + i] * w[(long)i * width + j];
            }
        }
    }
}

/* out[b, :] = bias + x[b, :] @ w. */
static void affine(int batch, int in, int width, const float *x, const float *w,
                   const float *bias, float *out)
{
    for (int b = 0; b < batch; b++) {
        memcpy(out + (long)b * width, bias, sizeof(float) * width);
    }
    add_product(batch, in, width, x, w, out);
}

typedef int v8i __attribute__((vector_size(32)));

static inline v8 splat8(float value)
{
    return (v8){0} + value;
}

static inline v8 clamp8(v8 x, float lo, float hi)
{
    const v8i below = x < splat8(lo), above = x > splat8(hi);
    const v8i keep = ~(below | above);
    return (v8)(((v8i)x & keep) | ((v8i)splat8(lo) & below) | ((v8i)splat8(hi) & above));
}

/*
 * exp of eight gate values in plain arithmetic (libm's expf is a call per value):
 * Cephes' range reduction and polynomial, relative error about 1e-7. Rounding to the
 * nearest integer adds and subtracts 1.5 * 2^23, which needs no branch.
 */
static inline v8 exp8(v8 x)
{
    x = clamp8(x, -87.0f, 88.0f);
    const v8 fn = (x * 1.44269504088896341f + 12582912.0f) - 12582912.0f;
    const v8 r = (x - fn * 0.693359375f) - fn * -2.12194440e-4f;
    v8 p = splat8(1.9875691500e-4f);
    p = p * r + 1.3981999507e-3f;
    p = p * r + 8.3334519073e-3f;
    p = p * r + 4.1665795894e-2f;
    p = p * r + 1.6666665459e-1f;
    p = p * r + 5.0000001201e-1f;
    p = p * r * r + r + 1.0f;
    const v8i bits = (__builtin_convertvector(fn, v8i) + 127) << 23;
    return p * (v8)bits;
}

static inline v8 sigmoid8(v8 x)
{
    return 1.0f / (1.0f + exp8(-x));
}

static inline v8 tanh8(v8 x)
{
    return 2.0f / (1.0f + exp8(-2.0f * x)) - 1.0f;
}

/*
 * One step for every person: gates_in [batch, 3h] (input projection with its bias) and
 * gates_hidden [batch, 3h] (state @ w_hidden + b_hidden) update state [batch, h];
 * gates_in advances by in_stride floats per person. h is a multiple of 8 (checked by
 * gru_loops.py).
 */
VECTOR_CLONES
static void update(int batch, int h, const float *gates_in, long in_stride,
                   const float *gates_hidden, float *state)
{
    for (int b = 0; b < batch; b++) {
        const float *gi = gates_in + b * in_stride;
        const float *gh = gates_hidden + (long)b * 3 * h;
        float *s = state + (long)b * h;
        for (int j = 0; j < h; j += 8) {
            const v8 r = sigmoid8(load8(gi + j) + load8(gh + j));
            const v8 z = sigmoid8(load8(gi + h + j) + load8(gh + h + j));
            const v8 n = tanh8(load8(gi + 2 * h + j) + r * load8(gh + 2 * h + j));
            store8(s + j, n + z * (load8(s + j) - n));
        }
    }
}

/*
 * Run steps frames: gates_in [batch, steps, 3h], state [batch, h] in and out.
 * scratch: batch * 3h floats.
 */
void gru_run(int batch, int steps, int h, const float *gates_in, const float *w_hidden,
             const float *b_hidden, float *state, float *scratch)
{
    for (int k = 0; k < steps; k++) {
        affine(batch, h, 3 * h, state, w_hidden, b_hidden, scratch);
        update(batch, h, gates_in + (long)k * 3 * h, (long)steps * 3 * h, scratch, state);
    }
}

static int argmax(const float *x, int n)
{
    int best = 0;
    for (int i = 1; i < n; i++) {
        if (x[i] > x[best]) {
            best = i;
        }
    }
    return best;
}

/*
 * Free-running label decoding: each step is fed the argmax of the previous step's
 * logits through a table of input gates per label, table [labels, 3h].
 * logits [batch, steps, labels] holds step 0 on entry; steps 1.. are written.
 * The head [head_in, labels] reads the first head_in values of the state, so that a
 * stack (d_F with e_L beside it) decodes from d_F's part.
 * scratch: batch * 3h floats.
 */
void gru_decode_labels(int batch, int steps, int h, int labels, int head_in,
                       const float *table, const float *w_hidden, const float *b_hidden,
                       const float *head_w, const float *head_b, float *state,
                       float *logits, float *scratch)
{
    float *gates_hidden = scratch;
    for (int k = 1; k < steps; k++) {
        affine(batch, h, 3 * h, state, w_hidden, b_hidden, gates_hidden);
        for (int b = 0; b < batch; b++) {
            const float *last = logits + ((long)b * steps + k - 1) * labels;
            const float *gates_in = table + (long)argmax(last, labels) * 3 * h;
            update(1, h, gates_in, 0, gates_hidden + (long)b * 3 * h, state + (long)b * h);
        }
        for (int b = 0; b < batch; b++) {
            affine(1, head_in, labels, state + (long)b * h, head_w, head_b,
                   logits + ((long)b * steps + k) * labels);
        }
    }
}

/*
 * f_G's free-running poses: each step's input gates are
 * prev @ w_pose + (prev - before) @ w_move + label_gates[:, k] (label part and bias),
 * and the next pose is prev + state @ head_w + head_b.
 * label_gates [batch, steps, 3h]; prev, before [batch, dim] (overwritten);
 * out [batch, steps, dim]. scratch: batch * (6h + dim) floats.
 */
void gru_generate(int batch, int steps, int h, int dim, const float *w_hidden,
                  const float *b_hidden, const float *w_pose, const float *w_move,
                  const float *label_gates, const float *head_w, const float *head_b,
                  float *prev, float *before, float *state, float *out, float *scratch)
{
    float *gates_in = scratch;
    float *gates_hidden = gates_in + (long)batch * 3 * h;
    float *move = gates_hidden + (long)batch * 3 * h;
    for (int k = 0; k < steps; k++) {
        for (int b = 0; b < batch; b++) {
            memcpy(gates_in + (long)b * 3 * h, label_gates + ((long)b * steps + k) * 3 * h,
                   sizeof(float) * 3 * h);
            for (int d = 0; d < dim; d++) {
                move[(long)b * dim + d] = prev[(long)b * dim + d] - before[(long)b * dim + d];
            }
        }
        add_product(batch, dim, 3 * h, prev, w_pose, gates_in);
        add_product(batch, dim, 3 * h, move, w_move, gates_in);
        affine(batch, h, 3 * h, state, w_hidden, b_hidden, gates_hidden);
        update(batch, h, gates_in, 3 * h, gates_hidden, state);
        memcpy(before, prev, sizeof(float) * batch * dim);
        affine(batch, h, dim, state, head_w, head_b, move);
        for (int b = 0; b < batch; b++) {
            for (int d = 0; d < dim; d++) {
                prev[(long)b * dim + d] += move[(long)b * dim + d];
            }
        }
        for (int b = 0; b < batch; b++) {
            memcpy(out + ((long)b * steps + k) * dim, prev + (long)b * dim,
                   sizeof(float) * dim);
        }
    }
}
