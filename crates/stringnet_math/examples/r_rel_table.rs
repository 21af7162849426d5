//! Prints the relative-edge table `R_rel(N)` for `N = 4..=MAX_N` (default 500) as TSV, the content
//! of `data/r_rel_table.tsv`, and its wall time on stderr.
//!
//! `cargo run --release -p stringnet_math --example r_rel_table [MAX_N] > crates/stringnet_math/data/r_rel_table.tsv`

use stringnet_math::min_defenders::{TABLE_MAX_N, r_rel_table, r_rel_table_tsv};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let max_n = match std::env::args().nth(1) {
        Some(a) => a.parse()?,
        None => TABLE_MAX_N,
    };
    let start = std::time::Instant::now();
    let rows = r_rel_table(max_n)?;
    print!("{}", r_rel_table_tsv(&rows));
    eprintln!(
        "{} rows in {:.1} s on {} threads",
        rows.len(),
        start.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    Ok(())
}
