//! Collects the figures of one bench run and prints them as the Markdown tables that go
//! into BENCHMARKS.md, each ratio next to the two figures it divides.

use std::fmt::Write;

/// Wall seconds of the repetitions of one measurement.
#[derive(Clone, Debug)]
pub struct Figure {
    runs: Vec<f64>,
}

impl Figure {
    pub fn new(mut runs: Vec<f64>) -> Figure {
        assert!(!runs.is_empty());
        runs.sort_by(f64::total_cmp);
        Figure { runs }
    }

    pub fn median(&self) -> f64 {
        let n = self.runs.len();
        if n % 2 == 1 {
            self.runs[n / 2]
        } else {
            0.5 * (self.runs[n / 2 - 1] + self.runs[n / 2])
        }
    }

    pub fn min(&self) -> f64 {
        self.runs[0]
    }

    pub fn max(&self) -> f64 {
        *self.runs.last().unwrap()
    }

    /// `median (min-max)` of `per(seconds)`, as text with `digits` decimals.
    fn spread(&self, per: impl Fn(f64) -> f64, digits: usize) -> String {
        let (a, b) = (per(self.min()), per(self.max()));
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        format!(
            "{:.*} ({:.*}–{:.*})",
            digits,
            per(self.median()),
            digits,
            lo,
            digits,
            hi
        )
    }
}

pub struct Report {
    full: bool,
    sections: Vec<(String, Vec<String>)>,
}

impl Report {
    pub fn new(full: bool) -> Report {
        Report {
            full,
            sections: Vec::new(),
        }
    }

    /// The rows of the table `title` (made with `header` on first use).
    pub fn section(&mut self, title: &str, header: &[&str]) -> &mut Vec<String> {
        if !self.sections.iter().any(|(t, _)| t == title) {
            let rows = vec![
                format!("| {} |", header.join(" | ")),
                format!("|{}", "---|".repeat(header.len())),
            ];
            self.sections.push((title.to_owned(), rows));
        }
        &mut self
            .sections
            .iter_mut()
            .find(|(t, _)| t == title)
            .unwrap()
            .1
    }

    /// Item 1 + 2: one step size. Real-time factors are simulated s per wall s.
    #[allow(clippy::too_many_arguments)]
    /// `cpu`: the process CPU seconds of the runs without and with CSV (the writer
    /// thread formats on another core, so wall and CPU cost differ).
    #[allow(clippy::too_many_arguments)]
    pub fn throughput(
        &mut self,
        step: &str,
        stop: f64,
        steps: f64,
        master: Figure,
        csv: Figure,
        cpu: (Figure, Figure),
        direct: Figure,
        setup: Figure,
    ) {
        let rtf = |s: f64| stop / s;
        let us = |s: f64| s / steps * 1e6;
        let rows = self.section(
            "1-2. Closed loop on keypoints.ssp (4 FMUs, Jacobi): real-time factor = simulated s / wall s, median (min–max) of 11 interleaved rounds",
            &["step", "simulated", "master, no CSV", "µs/step", "master + CSV of every output", "µs/step", "recording cost, wall", "recording cost, CPU", "direct in-process", "µs/step", "FMU / direct", "Simulation::new"],
        );
        rows.push(format!(
            "| {step} | {stop} s | {} | {:.2} | {} | {:.2} | {:.0} % | {:.0} % | {} | {:.2} | {:.3} | {:.1} ms |",
            master.spread(rtf, 0),
            us(master.median()),
            csv.spread(rtf, 0),
            us(csv.median()),
            (csv.median() / master.median() - 1.0) * 100.0,
            (cpu.1.median() / cpu.0.median() - 1.0) * 100.0,
            direct.spread(rtf, 0),
            us(direct.median()),
            master.median() / direct.median(),
            setup.median() * 1e3,
        ));
    }

    /// Item 4: one component's step, direct and through its FMU.
    pub fn per_step(
        &mut self,
        component: &str,
        steps: usize,
        direct: Figure,
        fmi: Figure,
        (outputs, get): (usize, Figure),
    ) {
        let ns = |s: f64| s / steps as f64 * 1e9;
        let rows = self.section(
            "4. Cost of one step of each component alone (10 ms, the closed loop's inputs replayed), ns, median (min–max)",
            &["component", "Model::step direct", "fmi2SetReal(inputs) + fmi2DoStep", "FMI layer ns/step", "fmi2GetReal(all Real outputs)"],
        );
        rows.push(format!(
            "| {component} | {} | {} | {:.0} | {} ({outputs} values) |",
            direct.spread(ns, 0),
            fmi.spread(ns, 0),
            ns(fmi.median()) - ns(direct.median()),
            get.spread(ns, 0)
        ));
    }

    /// Item 4: the FNN alone.
    pub fn fnn(
        &mut self,
        rules: usize,
        steps: usize,
        reference: Figure,
        forward: Figure,
        both: Figure,
    ) {
        let ns = |s: f64| s / steps as f64 * 1e9;
        let rows = self.section(
            "4. FNN alone (six inputs, normal draws across the universes), ns per call, median (min–max)",
            &["rules", "forward, per-rule loop (before)", "forward, level-by-level (now)", "speed-up", "forward + learn", "learn (difference)"],
        );
        rows.push(format!(
            "| {rules} | {} | {} | {:.1}x | {} | {:.0} |",
            reference.spread(ns, 0),
            forward.spread(ns, 0),
            reference.median() / forward.median(),
            both.spread(ns, 0),
            ns(both.median()) - ns(forward.median())
        ));
    }

    /// Item 3: fmpy against our master on the same run.
    pub fn versus(
        &mut self,
        what: &str,
        stop: f64,
        step: f64,
        fmpy: Figure,
        ours: Figure,
        agreement: String,
    ) {
        let rtf = |s: f64| stop / s;
        let steps = (stop / step).round();
        let rows = self.section(
            "3. Our master against fmpy on the same FMUs, same step and stop time: real-time factor, median (min–max)",
            &["fmpy run", "simulated", "fmpy", "µs/step", "our master", "µs/step", "master faster by", "results"],
        );
        rows.push(format!(
            "| {what} | {stop} s at {} ms | {} | {:.1} | {} | {:.2} | {:.1}x | {agreement} |",
            step * 1e3,
            fmpy.spread(rtf, 0),
            fmpy.median() / steps * 1e6,
            ours.spread(rtf, 0),
            ours.median() / steps * 1e6,
            fmpy.median() / ours.median()
        ));
    }

    /// Item 5: one sweep on 1 and on 2 threads.
    pub fn sweep(&mut self, runs: usize, steps: f64, one: f64, two: f64) {
        let rows = self.section(
            "5. Sweep throughput: experiments E1 + E2 (independent runs through the master, rayon pool), one run each",
            &["runs", "communication steps", "1 thread", "2 threads", "speed-up", "parallel efficiency t1/(2·t2)", "runs/s on 2 threads", "simulated s per wall s, 2 threads"],
        );
        rows.push(format!(
            "| {runs} | {steps:.0} | {one:.2} s | {two:.2} s | {:.2}x | {:.2} | {:.1} | {:.0} |",
            one / two,
            one / (2.0 * two),
            runs as f64 / two,
            steps * 0.01 / two
        ));
    }

    /// Issue 13: the same run with every FMU in a child process (`--isolate`), and one
    /// call's round trip to a host process against the same call in-process, for each
    /// transport: (its name, the isolated runs, the round trips).
    pub fn isolation(
        &mut self,
        stop: f64,
        steps: f64,
        in_process: Figure,
        calls: usize,
        local_call: Figure,
        transports: &[(&str, Figure, Figure)],
    ) {
        let rtf = |s: f64| stop / s;
        let us = |s: f64| s / calls as f64 * 1e6;
        let rows = self.section(
            "7. Isolated FMUs (--isolate: a host process per instance, or --isolate=together: one for the system; postcard frames through shared memory on Linux, over pipes elsewhere): keypoints.ssp at 10 ms, real-time factor and µs, median (min–max), in-process and each transport interleaved run by run",
            &["transport", "simulated", "in-process", "isolated", "isolated / in-process", "µs/step isolated", "fmi2GetReal in-process, µs", "fmi2GetReal round trip, µs"],
        );
        for (transport, isolated, remote_call) in transports {
            rows.push(format!(
                "| {transport} | {stop} s | {} | {} | {:.1}x | {:.1} | {} | {} |",
                in_process.spread(rtf, 0),
                isolated.spread(rtf, 0),
                isolated.median() / in_process.median(),
                isolated.median() / steps * 1e6,
                local_call.spread(us, 3),
                remote_call.spread(us, 1),
            ));
        }
    }

    /// Issue 15: our master on two minimal C FMUs against a bare C loop of the same
    /// coupling, without and with a CSV of the named columns.
    pub fn c_loop(
        &mut self,
        steps: f64,
        columns: usize,
        c_loop: Figure,
        master: Figure,
        csv: Figure,
    ) {
        let us = |s: f64| s / steps * 1e6;
        let rows = self.section(
            "8. Master overhead: VanDerPol -> Feedthrough (C test FMUs), 10 ms steps, µs per communication step, median (min–max)",
            &["steps", "bare C loop", "our master, no recording", "master / C loop", "master + CSV", "CSV columns", "recording cost"],
        );
        rows.push(format!(
            "| {steps:.0} | {} | {} | {:.1}x | {} | {columns} | {:.0} % |",
            c_loop.spread(us, 3),
            master.spread(us, 3),
            master.median() / c_loop.median(),
            csv.spread(us, 3),
            100.0 * (csv.median() / master.median() - 1.0),
        ));
    }

    /// A free-form line under a section (targets, notes).
    pub fn note(&mut self, title: &str, text: String) {
        self.sections.push((title.to_owned(), vec![text]));
    }

    pub fn markdown(&self) -> String {
        let mut out = String::new();
        if !self.full {
            writeln!(
                out,
                "(smoke run: one short iteration each, figures mean nothing)\n"
            )
            .unwrap();
        }
        for (title, rows) in &self.sections {
            writeln!(out, "### {title}\n").unwrap();
            for r in rows {
                writeln!(out, "{r}").unwrap();
            }
            writeln!(out).unwrap();
        }
        out
    }

    pub fn print(&self) {
        print!("{}", self.markdown());
    }
}
