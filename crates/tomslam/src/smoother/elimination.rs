//! Elimination of the pose chain in time order.
//!
//! The linearised problem is `min Σ‖A_f·δ − b_f‖²` over the steps `δ` of every keyframe pose
//! and landmark from its linearisation point. Its information matrix `Λ = Σ A_fᵀA_f` is block
//! tridiagonal in the poses with an arrow of landmark columns. Eliminating the poses one by
//! one in time order leaves, after pose `k`, a dense block over the next pose and the
//! landmarks mapped so far ([`Block`], at most `3 + 2m` wide), and a [`Conditional`] of pose `k`
//! given them. A new keyframe therefore costs one elimination of the previous tip pose,
//! `O((3 + 2m)²)`, and a solve of the block, `O((3 + 2m)³)`; the past poses are recovered by
//! back-substitution through the conditionals, `O(K·(3 + 2m))` for `K` keyframes.

use nalgebra::{DMatrix, DVector, Dyn, Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};

/// The information `(Λ, η)` of the pose at the tip of the chain and the mapped landmarks,
/// in the order `[x, y, φ, l_1x, l_1y, …]`, after every older pose has been eliminated.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    /// Information matrix (`(3 + 2m)²`).
    pub lambda: DMatrix<f64>,
    /// Information vector (`3 + 2m`).
    pub eta: DVector<f64>,
}

/// Pose `k` given the pose after it and the landmarks mapped when it was eliminated:
/// `R·δ_k = d − S·[δ_{k+1}; δ_l]` with `R` upper triangular.
#[derive(Clone, Debug, PartialEq)]
pub struct Conditional {
    /// Upper-triangular factor (3×3).
    pub r: Matrix3<f64>,
    /// Coupling to the next pose and the landmarks (`3 × (3 + 2m)`).
    pub s: DMatrix<f64>,
    /// Right-hand side.
    pub d: Vector3<f64>,
}

impl Conditional {
    /// `δ_k` from the solution `sep` of the next pose and (at least) the landmarks it
    /// depends on; `None` if `R` is singular.
    pub fn solve(&self, sep: &[f64]) -> Option<Vector3<f64>> {
        let mut rhs = self.d;
        for (col, &x) in self.s.as_slice().chunks_exact(3).zip(sep) {
            rhs[0] -= col[0] * x;
            rhs[1] -= col[1] * x;
            rhs[2] -= col[2] * x;
        }
        self.r.solve_upper_triangular(&rhs)
    }
}

impl Block {
    /// A block over one pose and no landmarks, without information.
    pub fn empty() -> Self {
        Self {
            lambda: DMatrix::zeros(3, 3),
            eta: DVector::zeros(3),
        }
    }

    /// Landmarks in the block.
    pub fn landmarks(&self) -> usize {
        (self.eta.len().saturating_sub(3)) / 2
    }

    /// Appends a landmark without information.
    pub fn grow(&mut self) {
        let n = self.eta.len();
        let lambda = std::mem::replace(&mut self.lambda, DMatrix::zeros(0, 0));
        self.lambda = lambda.resize(n + 2, n + 2, 0.0);
        let eta = std::mem::replace(&mut self.eta, DVector::zeros(0));
        self.eta = eta.resize_vertically(n + 2, 0.0);
    }

    /// Adds a whitened pose factor `‖A·δ_pose − b‖²`.
    pub fn add_pose(&mut self, a: &Matrix3<f64>, b: &Vector3<f64>) {
        let ata = a.transpose() * a;
        let atb = a.transpose() * b;
        let mut top = self.lambda.fixed_view_mut::<3, 3>(0, 0);
        top += ata;
        let mut e = self.eta.fixed_rows_mut::<3>(0);
        e += atb;
    }

    /// Adds a whitened observation factor `‖A_p·δ_pose + A_l·δ_j − b‖²` of landmark `j`
    /// (which must be in the block).
    pub fn add_observation(
        &mut self,
        j: usize,
        a_p: &Matrix2x3<f64>,
        a_l: &Matrix2<f64>,
        b: &Vector2<f64>,
    ) {
        let l = 3 + 2 * j;
        let pp = a_p.transpose() * a_p;
        let pl = a_p.transpose() * a_l;
        let ll = a_l.transpose() * a_l;
        let mut v = self.lambda.fixed_view_mut::<3, 3>(0, 0);
        v += pp;
        let mut v = self.lambda.fixed_view_mut::<3, 2>(0, l);
        v += pl;
        let mut v = self.lambda.fixed_view_mut::<2, 3>(l, 0);
        v += pl.transpose();
        let mut v = self.lambda.fixed_view_mut::<2, 2>(l, l);
        v += ll;
        let mut e = self.eta.fixed_rows_mut::<3>(0);
        e += a_p.transpose() * b;
        let mut e = self.eta.fixed_rows_mut::<2>(l);
        e += a_l.transpose() * b;
    }

    /// Adds the whitened odometry factor `‖A_t·δ_tip + A_n·δ_next − b‖²` to a new pose and
    /// eliminates the tip pose: afterwards the block is over the new pose and the same
    /// landmarks. Returns the tip pose's conditional; `None` (block unchanged) if its
    /// information is not positive definite.
    pub fn eliminate_into(
        &mut self,
        a_t: &Matrix3<f64>,
        a_n: &Matrix3<f64>,
        b: &Vector3<f64>,
    ) -> Option<Conditional> {
        let n = self.eta.len();
        let m_tt: Matrix3<f64> =
            self.lambda.fixed_view::<3, 3>(0, 0).into_owned() + a_t.transpose() * a_t;
        let l = m_tt.cholesky()?.l();
        // Λ_t,s = [A_tᵀA_n, Λ_t,landmarks] and η_t, then S = L⁻¹·Λ_t,s and d = L⁻¹·η_t.
        let mut lts = DMatrix::zeros(3, n);
        lts.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(a_t.transpose() * a_n));
        if n > 3 {
            lts.view_mut((0, 3), (3, n - 3))
                .copy_from(&self.lambda.view((0, 3), (3, n - 3)));
        }
        let eta_t = self.eta.fixed_rows::<3>(0).into_owned() + a_t.transpose() * b;
        let s = l.solve_lower_triangular(&lts)?;
        let d = l.solve_lower_triangular(&eta_t)?;
        // The new pose takes the tip's slot: its own information from the factor, no
        // landmark coupling yet; then the Schur complement Λ_ss − SᵀS, η_s − Sᵀd.
        self.lambda.rows_mut(0, 3).fill(0.0);
        self.lambda.columns_mut(0, 3).fill(0.0);
        self.lambda
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(a_n.transpose() * a_n));
        subtract_gram(&mut self.lambda, &s);
        self.eta
            .fixed_rows_mut::<3>(0)
            .copy_from(&(a_n.transpose() * b));
        self.eta.gemv_tr(-1.0, &s, &d, 1.0);
        Some(Conditional {
            r: l.transpose(),
            s,
            d,
        })
    }

    /// The Cholesky factor of `Λ`; `None` if `Λ` is not positive definite.
    pub fn factor(&self) -> Option<nalgebra::Cholesky<f64, Dyn>> {
        let sym = 0.5 * (&self.lambda + self.lambda.transpose());
        sym.cholesky()
    }
}

/// `Λ ← Λ − SᵀS` for a `3 × n` matrix `S` (a rank-3 update, written out: the generic product
/// would take one short dot product per entry).
fn subtract_gram(lambda: &mut DMatrix<f64>, s: &DMatrix<f64>) {
    let n = lambda.ncols();
    let sd = s.as_slice();
    let data = lambda.as_mut_slice();
    for j in 0..n {
        let (a, b, c) = (sd[3 * j], sd[3 * j + 1], sd[3 * j + 2]);
        let col = &mut data[j * n..(j + 1) * n];
        for (x, si) in col.iter_mut().zip(sd.chunks_exact(3)) {
            *x -= si[0] * a + si[1] * b + si[2] * c;
        }
    }
}
