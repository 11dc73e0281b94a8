//! encodings: truth-table tests of every at-most-one and cardinality encoding, decided
//! by a real solver (kissat) for every input assignment.

use crate::util::{kissat, require_solver};
use mapf_sat::amo::Amo;
use mapf_sat::cardinality::Cardinality;
use mapf_sat::Cnf;

/// Returns whether `cnf` plus units fixing `inputs` to `values` is satisfiable.
fn sat_with(cnf: &Cnf, inputs: &[i32], values: &[bool]) -> bool {
    let mut f = cnf.clone();
    for (&x, &v) in inputs.iter().zip(values) {
        f.add(&[if v { x } else { -x }]);
    }
    let mut text = Vec::new();
    f.write_dimacs(&[], &mut text).expect("write");
    kissat(&text).is_some()
}

macro_rules! amo_tests {
    ($($name:ident: $enc:expr,)*) => {$(
        #[test]
        fn $name() {
            if !require_solver("kissat") {
                return;
            }
            for n in 1..=6usize {
                let mut cnf = Cnf::new();
                let inputs: Vec<i32> = (0..n).map(|_| cnf.fresh()).collect();
                $enc.encode(&inputs, &mut cnf);
                for bits in 0..1u32 << n {
                    let values: Vec<bool> = (0..n).map(|i| bits >> i & 1 == 1).collect();
                    let expect = bits.count_ones() <= 1;
                    assert_eq!(sat_with(&cnf, &inputs, &values), expect, "n={n} inputs={values:?}");
                }
            }
        }
    )*};
}

amo_tests! {
    amo_pairwise: Amo::Pairwise,
    amo_ladder: Amo::Ladder,
    amo_by_size: Amo::BySize,
}

macro_rules! cardinality_tests {
    ($($name:ident: $enc:expr,)*) => {$(
        #[test]
        fn $name() {
            if !require_solver("kissat") {
                return;
            }
            // Unary groups as the cost variables form them, and all-singleton groups.
            for sizes in [&[2usize, 1, 3][..], &[1, 1, 1, 1, 1][..], &[4][..], &[3, 3][..]] {
                let n: usize = sizes.iter().sum();
                for k in 0..=n as u64 {
                    let mut cnf = Cnf::new();
                    let groups: Vec<Vec<i32>> =
                        sizes.iter().map(|&s| (0..s).map(|_| cnf.fresh()).collect()).collect();
                    // The unary structure the encodings may rely on: x_{j} -> x_{j-1}.
                    for g in &groups {
                        for w in g.windows(2) {
                            cnf.add(&[-w[1], w[0]]);
                        }
                    }
                    let inputs: Vec<i32> = groups.iter().flatten().copied().collect();
                    $enc.at_most(&groups, k, &mut cnf);
                    // Every prefix assignment: group i has its first c_i literals true.
                    let mut counts = vec![0usize; sizes.len()];
                    loop {
                        let values: Vec<bool> = sizes
                            .iter()
                            .zip(&counts)
                            .flat_map(|(&s, &c)| (0..s).map(move |j| j < c))
                            .collect();
                        let total: usize = counts.iter().sum();
                        assert_eq!(
                            sat_with(&cnf, &inputs, &values),
                            total as u64 <= k,
                            "sizes={sizes:?} k={k} counts={counts:?}"
                        );
                        let Some(i) = (0..sizes.len()).find(|&i| counts[i] < sizes[i]) else { break };
                        counts[i] += 1;
                        counts[..i].iter_mut().for_each(|c| *c = 0);
                    }
                }
            }
        }
    )*};
}

cardinality_tests! {
    cardinality_seqcounter: Cardinality::Seqcounter,
    cardinality_totalizer: Cardinality::Totalizer,
}
