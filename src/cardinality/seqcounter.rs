//! # Sequential counter (at most k)
//!
//! Register s_{i,j} means "at least j of x_1..x_i are true", kept only for
//! j <= min(i, k) (a count above i is impossible). For 2 <= i < n:
//! carry s_{i-1,j} -> s_{i,j}, increment x_i & s_{i-1,j-1} -> s_{i,j} (x_i -> s_{i,1}),
//! overflow x_i -> -s_{i-1,k}; and x_1 -> s_{1,1}, x_n -> -s_{n-1,k}.
//! For n > k >= 1 that is about (n - 1) k variables and 2nk clauses (exact counts in
//! docs/encoding.md); k = 0 is n unit clauses.
//!
//! Grown in place ([`Sequential`], the default engine's): registers s(i, j) "at least
//! j of the first i inputs", n * (k + 1) of them, the last register the bound's
//! assumption; new inputs are new rows, a larger k a new column.
//!
//! ## References
//! - C. Sinz, "Towards an Optimal CNF Encoding of Boolean Cardinality Constraints", CP 2005.

use crate::cnf::Cnf;

/// Adds sum(`lits`) <= `k`; requires `k < lits.len()`.
pub fn encode(lits: &[i32], k: usize, cnf: &mut Cnf) {
    let n = lits.len();
    debug_assert!(k < n);
    if k == 0 {
        for &x in lits {
            cnf.add(&[-x]);
        }
        return;
    }
    // The registers s_{i,1..=width} of one input i are consecutive variables from `first`.
    let (mut prev, mut prev_width) = (cnf.fresh(), 1usize);
    cnf.add(&[-lits[0], prev]);
    for (i, &x) in lits.iter().enumerate().take(n - 1).skip(1) {
        let width = (i + 1).min(k);
        let cur = cnf.fresh_block(width as u32);
        cnf.add(&[-x, cur]);
        for j in 0..width as i32 {
            if (j as usize) < prev_width {
                cnf.add(&[-(prev + j), cur + j]);
            }
            if j >= 1 {
                cnf.add(&[-x, -(prev + j - 1), cur + j]);
            }
        }
        if prev_width == k {
            cnf.add(&[-x, -(prev + k as i32 - 1)]);
        }
        (prev, prev_width) = (cur, width);
    }
    cnf.add(&[-lits[n - 1], -(prev + k as i32 - 1)]);
}

/// The sequential counter's registers.
#[derive(Default)]
pub struct Sequential {
    /// The inputs in the order they joined.
    inputs: Vec<i32>,
    /// Per agent: how many of its cost variables are inputs.
    taken: Vec<usize>,
    /// `regs[i][j]`: at least j + 1 of inputs 0..=i are true (j <= i, j < cap).
    regs: Vec<Vec<i32>>,
}

impl Sequential {
    pub(super) fn bound(&mut self, leaves: &[Vec<i32>], cap: usize, cnf: &mut Cnf) -> Option<i32> {
        self.taken.resize(self.taken.len().max(leaves.len()), 0);
        for (a, leaf) in leaves.iter().enumerate() {
            while self.taken[a] < leaf.len() {
                self.inputs.push(leaf[self.taken[a]]);
                self.taken[a] += 1;
            }
        }
        for i in 0..self.inputs.len() {
            let x = self.inputs[i];
            if self.regs.len() <= i {
                self.regs.push(Vec::new());
            }
            let width = (i + 1).min(cap);
            while self.regs[i].len() < width {
                let j = self.regs[i].len();
                let s = cnf.fresh();
                // x_i counts one more than the inputs before it.
                if j == 0 {
                    cnf.add(&[-x, s]);
                } else {
                    cnf.add(&[-x, -self.regs[i - 1][j - 1], s]);
                }
                if let Some(&before) = i.checked_sub(1).and_then(|h| self.regs[h].get(j)) {
                    cnf.add(&[-before, s]);
                }
                self.regs[i].push(s);
            }
        }
        let last = self.regs.last()?;
        last.get(cap - 1).map(|&s| -s)
    }
}
