/* The thesis's 3D scheme as a hand-tuned C kernel: the yardstick of issue 18's "twice the
 * tuned C kernel per core" (benches/ckernel.rs builds it with -O3 -march=native -ffast-math
 * -fopenmp-simd, feeds it the state `dropcal` dumped, and times it against the library on the same state).
 *
 * The same formulation as src/sph/sim.rs at the thesis's numerics: quintic kernel (eq. 3.9),
 * summation density with the wall counted (eq. 3.15), Tait pressure (γ = 7), Monaghan's
 * artificial viscosity on approaching pairs, the pairwise force with the thesis's cosine
 * profile (eq. 3.21) and the wall's wetted or non-wetted strength, the wall's summation
 * pressure (clamped at zero or not), the distance wet rule, Verlet candidate lists within h(1 + skin), and the leapfrog
 * of eqs. 3.23–3.24 at a fixed Δt. Written for speed the way a C programmer would: particles
 * as structure of arrays, each pair's terms evaluated inside its particle's loop (no stores,
 * both directions evaluated), branch-free pieces, and each particle's sums over its pairs
 * vectorised as reductions (`omp simd`: without it GCC 12 leaves the force loop scalar, and
 * the kernel runs 1.5x slower). Its results are the library's to round-off (the bench checks).
 *
 * usage: step DUMP STEPS [OUT]   prints "steps N fluid F seconds S"; OUT gets the final
 * positions and accelerations, one particle per line. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct {
    int n, nw;
    double h, alpha_w, m_fluid, m_wall, m_wall_density, rho0, tait_b;
    double visc_alpha, visc_beta, visc_c, visc_h;
    double k_ff, k_fw, k_fn, push_fw, push_fn, dt, g[3], t_gravity, gravity_ramp;
    double wet_radius, skin, max_compression;
    int wall_floor; /* clamp the wall's pressure at zero */
    long step;
    /* fluid */
    double *x, *y, *z, *vhx, *vhy, *vhz, *vx, *vy, *vz, *ax, *ay, *az, *rho, *prho2;
    double *bx, *by, *bz; /* positions at the last candidate build */
    /* wall */
    double *wx, *wy, *wz, *wrho0, *wrho, *wprho2;
    unsigned char *wet;
    long *wseen;
    long pass;
    /* candidate lists (CSR) and this step's pairs within h */
    int *cs, *cj, *ws, *wj; /* fluid and wall candidates */
    int *ps, *pj, *qs, *qj; /* pairs within h */
    double *pr, *qr;
    size_t ccap, wcap;
    /* wall cell grid, built once */
    double wlo[3], cell;
    int wdim[3];
    int *wcell_start, *wcell_items;
} S;

static void *xmalloc(size_t n) {
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
    return p;
}

static double rd(FILE *f, const char *key) {
    char k[64];
    double v;
    if (fscanf(f, "%63s %lf", k, &v) != 2 || strcmp(k, key) != 0) {
        fprintf(stderr, "dump: expected %s\n", key);
        exit(2);
    }
    return v;
}

/* the three clamped bases of the quintic, eq. 3.9 */
static inline double pos(double a) { return a > 0.0 ? a : 0.0; }

static inline double kw(const S *s, double r) {
    double t = 3.0 * r / s->h;
    double a = pos(3.0 - t), b = pos(2.0 - t), c = pos(1.0 - t);
    double a2 = a * a, b2 = b * b, c2 = c * c;
    return s->alpha_w * (a2 * a2 * a - 6.0 * b2 * b2 * b + 15.0 * c2 * c2 * c);
}

static inline double kdw(const S *s, double r) {
    double t = 3.0 * r / s->h;
    double a = pos(3.0 - t), b = pos(2.0 - t), c = pos(1.0 - t);
    double a2 = a * a, b2 = b * b, c2 = c * c;
    return -15.0 / s->h * s->alpha_w * (a2 * a2 - 6.0 * b2 * b2 + 15.0 * c2 * c2);
}

/* cos(πq/2) by its Taylor series to x^16 (the library's cos_half_pi) */
static inline double cos_half_pi(double q) {
    const double c0 = 1.0, c1 = -1.0 / 2, c2 = 1.0 / 24, c3 = -1.0 / 720, c4 = 1.0 / 40320,
                 c5 = -1.0 / 3628800, c6 = 1.0 / 479001600, c7 = -1.0 / 87178291200.0,
                 c8 = 1.0 / 20922789888000.0;
    double x = 0.5 * 3.14159265358979323846 * q, y = x * x, y2 = y * y, y4 = y2 * y2;
    double lo = (c0 + c1 * y) + y2 * (c2 + c3 * y);
    double hi = (c4 + c5 * y) + y2 * (c6 + c7 * y);
    return lo + y4 * (hi + y4 * c8);
}

static inline double tait(const S *s, double rho) {
    double q = rho / s->rho0, q2 = q * q, q4 = q2 * q2;
    return s->tait_b * (q4 * q2 * q - 1.0);
}

static inline double visc(const S *s, double vr, double r2, double rho_sum) {
    double phi = s->visc_h * vr / (r2 + 0.01 * s->visc_h * s->visc_h);
    double pi = (-s->visc_alpha * s->visc_c * phi + s->visc_beta * phi * phi) / (0.5 * rho_sum);
    return vr < 0.0 ? pi : 0.0;
}

static void load(S *s, const char *path) {
    FILE *f = fopen(path, "r");
    if (!f) {
        perror(path);
        exit(2);
    }
    char magic[64];
    if (fscanf(f, "%63s", magic) != 1 || strcmp(magic, "dropcal-ckernel-3d") != 0) {
        fprintf(stderr, "%s: not a dropcal-ckernel-3d dump\n", path);
        exit(2);
    }
    s->n = (int)rd(f, "n_fluid");
    s->nw = (int)rd(f, "n_wall");
    s->h = rd(f, "h");
    s->alpha_w = rd(f, "kernel_alpha");
    s->m_fluid = rd(f, "m_fluid");
    s->m_wall = rd(f, "m_wall");
    s->m_wall_density = rd(f, "m_wall_density");
    s->rho0 = rd(f, "rho0");
    s->tait_b = rd(f, "tait_b");
    s->visc_alpha = rd(f, "visc_alpha");
    s->visc_beta = rd(f, "visc_beta");
    s->visc_c = rd(f, "visc_c");
    s->visc_h = rd(f, "visc_h");
    s->k_ff = rd(f, "k_ff");
    s->k_fw = rd(f, "k_fw");
    s->k_fn = rd(f, "k_fn");
    s->push_fw = rd(f, "push_fw");
    s->push_fn = rd(f, "push_fn");
    s->dt = rd(f, "dt");
    s->g[0] = rd(f, "gx");
    s->g[1] = rd(f, "gy");
    s->g[2] = rd(f, "gz");
    s->t_gravity = rd(f, "t_gravity");
    s->gravity_ramp = rd(f, "gravity_ramp");
    s->wet_radius = rd(f, "wet_radius");
    s->skin = rd(f, "skin");
    s->max_compression = rd(f, "max_compression");
    s->wall_floor = rd(f, "wall_pressure_floor") != 0.0;
    s->step = (long)rd(f, "step");
    int n = s->n, nw = s->nw;
    double **fl[] = {&s->x,  &s->y,  &s->z,  &s->vhx, &s->vhy, &s->vhz, &s->vx, &s->vy,
                     &s->vz, &s->ax, &s->ay, &s->az,  &s->rho, &s->prho2, &s->bx, &s->by, &s->bz};
    for (size_t k = 0; k < sizeof fl / sizeof *fl; k++) *fl[k] = xmalloc(n * sizeof(double));
    for (int i = 0; i < n; i++) {
        double *v[] = {&s->x[i],  &s->y[i],  &s->z[i],  &s->vhx[i], &s->vhy[i], &s->vhz[i],
                       &s->vx[i], &s->vy[i], &s->vz[i], &s->ax[i],  &s->ay[i],  &s->az[i]};
        for (int k = 0; k < 12; k++)
            if (fscanf(f, "%lf", v[k]) != 1) {
                fprintf(stderr, "dump: fluid particle %d\n", i);
                exit(2);
            }
    }
    double **wl[] = {&s->wx, &s->wy, &s->wz, &s->wrho0, &s->wrho, &s->wprho2};
    for (size_t k = 0; k < sizeof wl / sizeof *wl; k++) *wl[k] = xmalloc(nw * sizeof(double));
    s->wet = xmalloc(nw);
    s->wseen = xmalloc(nw * sizeof(long));
    for (int j = 0; j < nw; j++) {
        int wet;
        if (fscanf(f, "%lf %lf %lf %lf %d", &s->wx[j], &s->wy[j], &s->wz[j], &s->wrho0[j], &wet) !=
            5) {
            fprintf(stderr, "dump: wall particle %d\n", j);
            exit(2);
        }
        s->wet[j] = (unsigned char)wet;
        s->wseen[j] = 0;
        s->wrho[j] = s->wrho0[j];
        s->wprho2[j] = 0.0;
    }
    fclose(f);
    s->pass = 0;
    s->cs = xmalloc((n + 1) * sizeof(int));
    s->ws = xmalloc((n + 1) * sizeof(int));
    s->ps = xmalloc((n + 1) * sizeof(int));
    s->qs = xmalloc((n + 1) * sizeof(int));
    s->ccap = s->wcap = 0;
    s->cj = s->wj = s->pj = s->qj = NULL;
    s->pr = s->qr = NULL;
    /* the wall's cell grid */
    s->cell = s->h * (1.0 + s->skin);
    double hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int d = 0; d < 3; d++) s->wlo[d] = INFINITY;
    for (int j = 0; j < nw; j++) {
        double p[3] = {s->wx[j], s->wy[j], s->wz[j]};
        for (int d = 0; d < 3; d++) {
            if (p[d] < s->wlo[d]) s->wlo[d] = p[d];
            if (p[d] > hi[d]) hi[d] = p[d];
        }
    }
    long cells = 1;
    for (int d = 0; d < 3; d++) {
        s->wdim[d] = nw ? (int)((hi[d] - s->wlo[d]) / s->cell) + 1 : 1;
        cells *= s->wdim[d];
    }
    s->wcell_start = calloc(cells + 1, sizeof(int));
    s->wcell_items = xmalloc(nw * sizeof(int));
    int *key = xmalloc(nw * sizeof(int));
    for (int j = 0; j < nw; j++) {
        int c[3];
        double p[3] = {s->wx[j], s->wy[j], s->wz[j]};
        for (int d = 0; d < 3; d++) c[d] = (int)((p[d] - s->wlo[d]) / s->cell);
        key[j] = (c[2] * s->wdim[1] + c[1]) * s->wdim[0] + c[0];
        s->wcell_start[key[j] + 1]++;
    }
    for (long c = 0; c < cells; c++) s->wcell_start[c + 1] += s->wcell_start[c];
    int *fill = xmalloc(cells * sizeof(int));
    memcpy(fill, s->wcell_start, cells * sizeof(int));
    for (int j = 0; j < nw; j++) s->wcell_items[fill[key[j]]++] = j;
    free(fill);
    free(key);
}

static void reserve(S *s, size_t need_c, size_t need_w) {
    if (need_c > s->ccap) {
        s->ccap = need_c + need_c / 4;
        s->cj = realloc(s->cj, s->ccap * sizeof(int));
        s->pj = realloc(s->pj, s->ccap * sizeof(int));
        s->pr = realloc(s->pr, s->ccap * sizeof(double));
    }
    if (need_w > s->wcap) {
        s->wcap = need_w + need_w / 4;
        s->wj = realloc(s->wj, s->wcap * sizeof(int));
        s->qj = realloc(s->qj, s->wcap * sizeof(int));
        s->qr = realloc(s->qr, s->wcap * sizeof(double));
    }
    if (!s->cj || !s->pj || !s->pr || !s->wj || !s->qj || !s->qr) {
        fprintf(stderr, "out of memory\n");
        exit(2);
    }
}

/* Verlet candidates within h(1 + skin): the fluid's own cell grid, rebuilt, and the wall's */
static void build(S *s) {
    int n = s->n;
    double cell = s->cell, hs2 = cell * cell, lo[3] = {INFINITY, INFINITY, INFINITY},
           hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < n; i++) {
        double p[3] = {s->x[i], s->y[i], s->z[i]};
        for (int d = 0; d < 3; d++) {
            if (p[d] < lo[d]) lo[d] = p[d];
            if (p[d] > hi[d]) hi[d] = p[d];
        }
    }
    int dim[3];
    long cells = 1;
    for (int d = 0; d < 3; d++) {
        dim[d] = (int)((hi[d] - lo[d]) / cell) + 1;
        cells *= dim[d];
    }
    int *start = calloc(cells + 1, sizeof(int)), *items = xmalloc(n * sizeof(int)),
        *key = xmalloc(n * sizeof(int));
    for (int i = 0; i < n; i++) {
        int cx = (int)((s->x[i] - lo[0]) / cell), cy = (int)((s->y[i] - lo[1]) / cell),
            cz = (int)((s->z[i] - lo[2]) / cell);
        key[i] = (cz * dim[1] + cy) * dim[0] + cx;
        start[key[i] + 1]++;
    }
    for (long c = 0; c < cells; c++) start[c + 1] += start[c];
    int *fill = xmalloc(cells * sizeof(int));
    memcpy(fill, start, cells * sizeof(int));
    for (int i = 0; i < n; i++) items[fill[key[i]]++] = i;
    free(fill);
    size_t nc = 0, nwc = 0;
    for (int i = 0; i < n; i++) {
        reserve(s, nc + 4096, nwc + 4096);
        s->cs[i] = (int)nc;
        s->ws[i] = (int)nwc;
        int c[3] = {(int)((s->x[i] - lo[0]) / cell), (int)((s->y[i] - lo[1]) / cell),
                    (int)((s->z[i] - lo[2]) / cell)};
        for (int dz = -1; dz <= 1; dz++)
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    int cx = c[0] + dx, cy = c[1] + dy, cz = c[2] + dz;
                    if (cx < 0 || cy < 0 || cz < 0 || cx >= dim[0] || cy >= dim[1] || cz >= dim[2])
                        continue;
                    int k = (cz * dim[1] + cy) * dim[0] + cx;
                    for (int e = start[k]; e < start[k + 1]; e++) {
                        int j = items[e];
                        double rx = s->x[i] - s->x[j], ry = s->y[i] - s->y[j],
                               rz = s->z[i] - s->z[j];
                        if (j != i && rx * rx + ry * ry + rz * rz < hs2) s->cj[nc++] = j;
                    }
                }
        if (s->nw) {
            int w[3];
            double p[3] = {s->x[i], s->y[i], s->z[i]};
            for (int d = 0; d < 3; d++) w[d] = (int)floor((p[d] - s->wlo[d]) / cell);
            for (int dz = -1; dz <= 1; dz++)
                for (int dy = -1; dy <= 1; dy++)
                    for (int dx = -1; dx <= 1; dx++) {
                        int cx = w[0] + dx, cy = w[1] + dy, cz = w[2] + dz;
                        if (cx < 0 || cy < 0 || cz < 0 || cx >= s->wdim[0] || cy >= s->wdim[1] ||
                            cz >= s->wdim[2])
                            continue;
                        int k = (cz * s->wdim[1] + cy) * s->wdim[0] + cx;
                        for (int e = s->wcell_start[k]; e < s->wcell_start[k + 1]; e++) {
                            int j = s->wcell_items[e];
                            double rx = s->x[i] - s->wx[j], ry = s->y[i] - s->wy[j],
                                   rz = s->z[i] - s->wz[j];
                            if (rx * rx + ry * ry + rz * rz < hs2) s->wj[nwc++] = j;
                        }
                    }
        }
    }
    s->cs[n] = (int)nc;
    s->ws[n] = (int)nwc;
    memcpy(s->bx, s->x, n * sizeof(double));
    memcpy(s->by, s->y, n * sizeof(double));
    memcpy(s->bz, s->z, n * sizeof(double));
    free(start);
    free(items);
    free(key);
}

static int needs_rebuild(const S *s) {
    double half = 0.5 * s->skin * s->h, lim2 = half * half;
    int moved = 0;
    for (int i = 0; i < s->n; i++) {
        double dx = s->x[i] - s->bx[i], dy = s->y[i] - s->by[i], dz = s->z[i] - s->bz[i];
        moved |= dx * dx + dy * dy + dz * dz > lim2;
    }
    return moved;
}

/* this step's pairs within h, written unconditionally and kept by advancing the end */
static void pairs(S *s) {
    const double h2 = s->h * s->h;
    const double *x = s->x, *y = s->y, *z = s->z;
    int np = 0, nq = 0;
    for (int i = 0; i < s->n; i++) {
        s->ps[i] = np;
        s->qs[i] = nq;
        double xi = x[i], yi = y[i], zi = z[i];
        for (int e = s->cs[i]; e < s->cs[i + 1]; e++) {
            int j = s->cj[e];
            double rx = xi - x[j], ry = yi - y[j], rz = zi - z[j], r2 = rx * rx + ry * ry + rz * rz;
            s->pj[np] = j;
            s->pr[np] = sqrt(r2);
            np += r2 < h2;
        }
        for (int e = s->ws[i]; e < s->ws[i + 1]; e++) {
            int j = s->wj[e];
            double rx = xi - s->wx[j], ry = yi - s->wy[j], rz = zi - s->wz[j],
                   r2 = rx * rx + ry * ry + rz * rz;
            s->qj[nq] = j;
            s->qr[nq] = sqrt(r2);
            nq += r2 < h2;
        }
    }
    s->ps[s->n] = np;
    s->qs[s->n] = nq;
}

static void wet_and_density(S *s) {
    const int n = s->n;
    for (int e = 0; e < s->qs[n]; e++)
        if (s->qr[e] <= s->wet_radius) s->wet[s->qj[e]] = 1;
    const double w0 = kw(s, 0.0), mf = s->m_fluid, mw = s->m_wall_density;
    for (int i = 0; i < n; i++) {
        double sf = 0.0, sw = 0.0;
#pragma omp simd reduction(+ : sf)
        for (int e = s->ps[i]; e < s->ps[i + 1]; e++) sf += kw(s, s->pr[e]);
#pragma omp simd reduction(+ : sw)
        for (int e = s->qs[i]; e < s->qs[i + 1]; e++) sw += kw(s, s->qr[e]);
        double rho = mf * (w0 + sf) + mw * sw;
        s->rho[i] = rho;
        s->prho2[i] = tait(s, rho) / (rho * rho);
    }
    /* the wall's density: its fixed part plus the fluid's, then its pressure */
    s->pass++;
    for (int i = 0; i < n; i++)
        for (int e = s->qs[i]; e < s->qs[i + 1]; e++) {
            int j = s->qj[e];
            if (s->wseen[j] != s->pass) {
                s->wseen[j] = s->pass;
                s->wrho[j] = s->wrho0[j];
            }
            s->wrho[j] += mf * kw(s, s->qr[e]);
        }
    for (int i = 0; i < n; i++)
        for (int e = s->qs[i]; e < s->qs[i + 1]; e++) {
            int j = s->qj[e];
            double r = s->wrho[j], p = tait(s, r);
            p = s->wall_floor && p < 0.0 ? 0.0 : p;
            s->wprho2[j] = p / (r * r);
        }
}

static void forces(S *s) {
    const int n = s->n;
    const double m = s->m_fluid, mw = s->m_wall, inv_h = 1.0 / s->h, kff = s->k_ff;
    const double *x = s->x, *y = s->y, *z = s->z, *vx = s->vx, *vy = s->vy, *vz = s->vz;
    const double *rho = s->rho, *prho2 = s->prho2;
    double t = s->step * s->dt, gf = 0.0;
    if (t >= s->t_gravity)
        gf = (s->gravity_ramp > 0.0 && t < s->t_gravity + s->gravity_ramp)
                 ? (t - s->t_gravity) / s->gravity_ramp
                 : 1.0;
    for (int i = 0; i < n; i++) {
        double xi = x[i], yi = y[i], zi = z[i], vxi = vx[i], vyi = vy[i], vzi = vz[i];
        double ri = rho[i], pi = prho2[i], sx = 0.0, sy = 0.0, sz = 0.0;
#pragma omp simd reduction(+ : sx, sy, sz)
        for (int e = s->ps[i]; e < s->ps[i + 1]; e++) {
            int j = s->pj[e];
            double r = s->pr[e];
            double rx = xi - x[j], ry = yi - y[j], rz = zi - z[j];
            double vr = (vxi - vx[j]) * rx + (vyi - vy[j]) * ry + (vzi - vz[j]) * rz;
            double c = pi + prho2[j] + visc(s, vr, r * r, ri + rho[j]);
            double g = (-m * c * kdw(s, r) - kff * cos_half_pi(r * inv_h)) / r;
            g = r > 0.0 ? g : 0.0;
            sx += g * rx;
            sy += g * ry;
            sz += g * rz;
        }
#pragma omp simd reduction(+ : sx, sy, sz)
        for (int e = s->qs[i]; e < s->qs[i + 1]; e++) {
            int j = s->qj[e];
            double r = s->qr[e];
            double rx = xi - s->wx[j], ry = yi - s->wy[j], rz = zi - s->wz[j];
            double vr = vxi * rx + vyi * ry + vzi * rz;
            double c = pi + s->wprho2[j] + visc(s, vr, r * r, ri + s->wrho[j]);
            int wet = s->wet[j];
            double push = wet ? s->push_fw : s->push_fn, k = wet ? s->k_fw : s->k_fn;
            double g = (-mw * c * kdw(s, r) * push - k * cos_half_pi(r * inv_h)) / r;
            g = r > 0.0 ? g : 0.0;
            sx += g * rx;
            sy += g * ry;
            sz += g * rz;
        }
        s->ax[i] = sx + gf * s->g[0];
        s->ay[i] = sy + gf * s->g[1];
        s->az[i] = sz + gf * s->g[2];
    }
}

static void accelerations(S *s) {
    if (needs_rebuild(s)) build(s);
    pairs(s);
    wet_and_density(s);
    forces(s);
}

/* one leapfrog step (eqs. 3.23–3.24) and the blow-up checks; 0 on success */
static int step(S *s) {
    const int n = s->n;
    const double dt = s->dt;
    for (int i = 0; i < n; i++) {
        s->vhx[i] += dt * s->ax[i];
        s->vhy[i] += dt * s->ay[i];
        s->vhz[i] += dt * s->az[i];
        s->x[i] += dt * s->vhx[i];
        s->y[i] += dt * s->vhy[i];
        s->z[i] += dt * s->vhz[i];
    }
    s->step++;
    int bad = 0;
    for (int i = 0; i < n; i++) bad |= !isfinite(s->x[i] + s->y[i] + s->z[i]);
    if (bad) return 1;
    for (int i = 0; i < n; i++) {
        s->vx[i] = s->vhx[i] + 0.5 * dt * s->ax[i];
        s->vy[i] = s->vhy[i] + 0.5 * dt * s->ay[i];
        s->vz[i] = s->vhz[i] + 0.5 * dt * s->az[i];
    }
    accelerations(s);
    for (int i = 0; i < n; i++)
        bad |= !isfinite(s->ax[i] + s->ay[i] + s->az[i]) ||
               s->rho[i] / s->rho0 - 1.0 > s->max_compression;
    return bad;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s DUMP STEPS [OUT]\n", argv[0]);
        return 2;
    }
    S s;
    load(&s, argv[1]);
    long steps = atol(argv[2]);
    build(&s);
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (long k = 0; k < steps; k++)
        if (step(&s)) {
            fprintf(stderr, "unstable at step %ld\n", s.step);
            return 1;
        }
    clock_gettime(CLOCK_MONOTONIC, &b);
    double secs = (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec);
    printf("steps %ld fluid %d seconds %.6f\n", steps, s.n, secs);
    if (argc > 3) {
        FILE *f = fopen(argv[3], "w");
        if (!f) {
            perror(argv[3]);
            return 2;
        }
        for (int i = 0; i < s.n; i++)
            fprintf(f, "%.17e %.17e %.17e %.17e %.17e %.17e\n", s.x[i], s.y[i], s.z[i], s.ax[i],
                    s.ay[i], s.az[i]);
        fclose(f);
    }
    return 0;
}
