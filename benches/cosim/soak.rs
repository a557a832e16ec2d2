//! Soak (issue 24): ten million communication steps of keypoints.ssp in one process and
//! one `Simulation`, the process's resident memory and open file descriptors sampled
//! every tenth of the run. Nothing may grow with the steps: a leak of a few bytes a step
//! would be tens of megabytes here, a descriptor left open per step ten million.

use std::hint::black_box;
use std::time::Instant;

use tunnel_cosim::master::Simulation;

use super::{options, scenario, Plan, Report};

/// Resident memory of this process in KiB (`/proc/self/statm`), and its open file
/// descriptors (`/proc/self/fd`, the listing's own one not counted).
fn sample() -> (u64, usize) {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: u64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.parse().ok())
        .expect("resident pages in statm");
    // SAFETY: sysconf reads a constant of the system.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as u64;
    let fds = std::fs::read_dir("/proc/self/fd")
        .expect("/proc/self/fd")
        .count()
        - 1;
    (pages * page / 1024, fds)
}

pub fn keypoints_steps(plan: Plan, report: &mut Report) {
    let steps = plan.soak_steps;
    let spec = scenario("keypoints");
    let o = options(0.01, steps as f64 * 0.01);
    let before = sample();
    let mut sim = Simulation::new(&spec, &o).unwrap();
    let every = (steps / 10).max(1);
    let mut samples = vec![(0, sample())];
    let mut rows = 0usize;
    let t0 = Instant::now();
    sim.run(|_, v| {
        black_box(v);
        rows += 1;
        if rows.is_multiple_of(every) {
            samples.push((rows, sample()));
        }
        Ok(())
    })
    .unwrap();
    let wall = t0.elapsed().as_secs_f64();
    sim.finish().unwrap();
    let after = sample();
    let recorded_steps = rows.saturating_sub(1); // the first row is the start time
    let (first, last) = (samples[1].1, samples[samples.len() - 1].1);
    let rss: Vec<u64> = samples.iter().map(|(_, (kib, _))| *kib).collect();
    let fds: Vec<usize> = samples.iter().map(|(_, (_, n))| *n).collect();
    let table = report.section(
        "10. Soak: keypoints.ssp at 10 ms in one process, one Simulation, resident memory (RSS) and open file descriptors sampled every tenth of the steps",
        &["communication steps", "wall", "µs/step", "RSS before setup", "RSS at the first tenth", "RSS at the end", "RSS min–max over the run", "growth first tenth → end", "fds before setup", "fds during the run (min–max)", "fds after finish"],
    );
    table.push(format!(
        "| {recorded_steps} | {wall:.1} s | {:.2} | {:.1} MiB | {:.1} MiB | {:.1} MiB | {:.1}–{:.1} MiB | {:+} KiB | {} | {}–{} | {} |",
        wall / recorded_steps.max(1) as f64 * 1e6,
        before.0 as f64 / 1024.0,
        first.0 as f64 / 1024.0,
        last.0 as f64 / 1024.0,
        *rss.iter().min().unwrap() as f64 / 1024.0,
        *rss.iter().max().unwrap() as f64 / 1024.0,
        last.0 as i64 - first.0 as i64,
        before.1,
        fds.iter().min().unwrap(),
        fds.iter().max().unwrap(),
        after.1,
    ));
    let trace: Vec<String> = samples
        .iter()
        .map(|(r, (kib, n))| format!("{r}: {kib} KiB, {n} fds"))
        .collect();
    report.note("10a. Soak samples (row: RSS, open fds)", trace.join("; "));
}
