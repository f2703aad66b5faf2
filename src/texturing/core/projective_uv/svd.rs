//! A small dense SVD (one-sided Jacobi after a Householder QR), written here for the fits.

/// Singular value decomposition `A = U Σ Vᵀ` of a small `m × n` matrix (`m` padded up to `n`)
/// by one-sided Jacobi rotations; values sorted in decreasing order.
pub(super) struct Svd {
    /// Singular values, decreasing.
    pub(super) values: Vec<f64>,
    /// `A V` (columns `σ_k u_k`), `m × n` row-major, in the sorted order.
    pub(super) av: Vec<f64>,
    /// `V`, `n × n` row-major, columns in the sorted order.
    pub(super) v: Vec<f64>,
    m: usize,
    n: usize,
}

impl Svd {
    /// The SVD of `a`; a tall matrix is first reduced to its `n × n` triangle `R` (`A = Q R`,
    /// same singular values and `V`), so the rotations cost `O(n³)` whatever the point count.
    pub(super) fn new(a: &[f64], rows: usize, n: usize) -> Self {
        if rows > n {
            let (r, _) = triangularise(a, rows, n, &[]);
            Self::jacobi(&r, n, n)
        } else {
            Self::jacobi(a, rows, n)
        }
    }

    /// Least squares `A x ≈ b` through `A = Q R`: the SVD of `R` and the solution.
    pub(super) fn least_squares(a: &[f64], rows: usize, n: usize, b: &[f64]) -> (Self, Vec<f64>) {
        let (r, qtb) = triangularise(a, rows, n, b);
        let svd = Self::jacobi(&r, n, n);
        let x = svd.solve(&qtb);
        (svd, x)
    }

    pub(super) fn jacobi(a: &[f64], rows: usize, n: usize) -> Self {
        let m = rows.max(n);
        let mut w = vec![0.0; m * n];
        w[..rows * n].copy_from_slice(&a[..rows * n]);
        let mut v: Vec<f64> = (0..n * n)
            .map(|k| if k / n == k % n { 1.0 } else { 0.0 })
            .collect();
        for _sweep in 0..80 {
            let mut rotated = false;
            for p in 0..n {
                for q in p + 1..n {
                    rotated |= rotate(&mut w, &mut v, m, n, p, q);
                }
            }
            if !rotated {
                break;
            }
        }
        let norms: Vec<f64> = (0..n)
            .map(|k| (0..m).map(|r| w[r * n + k].powi(2)).sum::<f64>().sqrt())
            .collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|x, y| norms[*y].total_cmp(&norms[*x]));
        let permute = |src: &[f64], rows: usize| {
            let mut out = vec![0.0; rows * n];
            for r in 0..rows {
                for (k, &o) in order.iter().enumerate() {
                    out[r * n + k] = src[r * n + o];
                }
            }
            out
        };
        Self {
            values: order.iter().map(|&k| norms[k]).collect(),
            av: permute(&w, m),
            v: permute(&v, n),
            m,
            n,
        }
    }

    /// Column `k` of `V`.
    pub(super) fn column(&self, k: usize) -> Vec<f64> {
        (0..self.n).map(|r| self.v[r * self.n + k]).collect()
    }

    /// Least-squares solution of `A x = b`: `x = Σ_k ((A v_k) · b / σ_k²) v_k`.
    fn solve(&self, b: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; self.n];
        let cutoff = 1e-12 * self.values[0];
        for k in 0..self.n {
            let s = self.values[k];
            if s <= cutoff {
                continue;
            }
            let dot: f64 = (0..b.len().min(self.m))
                .map(|r| self.av[r * self.n + k] * b[r])
                .sum();
            let coef = dot / (s * s);
            for (r, xr) in x.iter_mut().enumerate() {
                *xr += coef * self.v[r * self.n + k];
            }
        }
        x
    }
}

/// Householder QR of the `rows × n` matrix `a` (`rows >= n`): the `n × n` upper triangle `R`
/// and the first `n` entries of `Qᵀ b` (empty if `b` is).
fn triangularise(a: &[f64], rows: usize, n: usize, b: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut w = a[..rows * n].to_vec();
    let mut rhs = b.to_vec();
    for k in 0..n.min(rows) {
        let norm = (k..rows).map(|r| w[r * n + k].powi(2)).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        let alpha = if w[k * n + k] > 0.0 { -norm } else { norm };
        // v = x - alpha e1, stored in place of column k below the diagonal.
        let mut v: Vec<f64> = (k..rows).map(|r| w[r * n + k]).collect();
        v[0] -= alpha;
        let vv: f64 = v.iter().map(|x| x * x).sum();
        if vv == 0.0 {
            continue;
        }
        for c in k..n {
            let dot: f64 = v
                .iter()
                .enumerate()
                .map(|(i, vi)| vi * w[(k + i) * n + c])
                .sum();
            let f = 2.0 * dot / vv;
            for (i, vi) in v.iter().enumerate() {
                w[(k + i) * n + c] -= f * vi;
            }
        }
        if !rhs.is_empty() {
            let dot: f64 = v.iter().enumerate().map(|(i, vi)| vi * rhs[k + i]).sum();
            let f = 2.0 * dot / vv;
            for (i, vi) in v.iter().enumerate() {
                rhs[k + i] -= f * vi;
            }
        }
    }
    let mut r = vec![0.0; n * n];
    for row in 0..n.min(rows) {
        for c in row..n {
            r[row * n + c] = w[row * n + c];
        }
    }
    rhs.truncate(n);
    (r, rhs)
}

/// One Jacobi rotation orthogonalising columns `p` and `q`; false if they already are.
fn rotate(w: &mut [f64], v: &mut [f64], m: usize, n: usize, p: usize, q: usize) -> bool {
    let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
    for r in 0..m {
        let (x, y) = (w[r * n + p], w[r * n + q]);
        alpha += x * x;
        beta += y * y;
        gamma += x * y;
    }
    if gamma == 0.0 || gamma.abs() <= 1e-15 * (alpha * beta).sqrt() {
        return false;
    }
    let zeta = (beta - alpha) / (2.0 * gamma);
    let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
    let t = if zeta == 0.0 { 1.0 } else { t };
    let c = 1.0 / (1.0 + t * t).sqrt();
    let s = c * t;
    for (mat, rows) in [(w, m), (v, n)] {
        for r in 0..rows {
            let (x, y) = (mat[r * n + p], mat[r * n + q]);
            mat[r * n + p] = c * x - s * y;
            mat[r * n + q] = s * x + c * y;
        }
    }
    true
}
