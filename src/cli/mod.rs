//! The headless command line: a stable interface for scripts, tests and CI. One file per
//! subcommand; this one holds what they share.
//!
//! # Changes
//!
//! What changed on purpose for scripts and users, in full (the README lists them short):
//!
//! - **Multi-harmonic balance is the default solver** wherever none is named (`sweep`, `map`,
//!   `optimize`, `render`, `link`, the explorer), so their numbers now agree with the simulation
//!   (the capped friction-work optimum moves from p = 5.888·10⁴ to 5.021·10⁴ N/m²). The first
//!   harmonic stays by name: `--solver hb|closed-form`; `map --gpu` scans the closed form. Older
//!   state files and links open with the first harmonic, as they were made.
//! - `stable: null` (flag `stability-unknown`) where neither Hill's method nor the bounded
//!   simulation can tell, e.g. far above the resonance; it was `false`. A mean torque below 10⁻⁹
//!   of the slip torque counts as none in the balances.
//! - Exit 2, not 1, for "no steady state"; `--shard K/N` takes N ≤ 4096; parts carry a digest that
//!   `merge` checks; `--out` keeps a file's permissions and refuses a read-only one.
//! - `map`/`optimize` take `--subject-to NAME<=VALUE`; JSON gains `subject_to`, the `infeasible`
//!   flag bit (64), an optimum's `on_limit` and `limits`. Maps of followed peaks start each cell
//!   from other neighbours than before (the same answer to the solver's tolerance).
//! - The Design view opens on friction work at γ = 0.3 under the capped law; "Reset to the paper"
//!   keeps the view; Ctrl+C copies the link to the system clipboard; legends use the sliders' units.
//! - Version 0.2.0: `--shard K/N` shares out tiles, not every N-th cell, and multi-harmonic maps
//!   follow peaks only within a tile (their cells differ from 0.1.0's to the solver's tolerance;
//!   sharded and whole maps now agree bit for bit); parts carry `version`, `definition` and
//!   `command`, and parts of 0.1.0 are refused. New: `map --resume`, `--checkpoint-every`,
//!   `merge --check`, `--allow-versions`, `cluster-script`.
//! - A map of multi-harmonic band figures is cut into at least 128 tiles of followed peaks where
//!   it can be (256 before), so small maps have longer tiles: a 32 × 32 map tiles of 8 (was 4),
//!   a 16 × 16 one tiles of 2 (was single cells), which takes at most 128 shards (`--shard K/N`
//!   refuses N above the map's tiles, naming them). Cells move by up to 0.9 % (each followed
//!   from other neighbours): on the 32 × 32 capped map the largest gap to the simulation is
//!   0.67 %, against 0.90 % before. 21 % less CPU on 32 × 32, half on 16 × 16.
//! - `map --format png` labels its axes and its best cells in the explorer's units (p in
//!   10⁵ N/m², lengths in mm, G in GPa: `model::params::KEYS`' `ui` scale), where it used SI; the
//!   best cells' keys with 3 significant digits, as the panel shows them (4 before). It is
//!   drawn by the explorer's own map code, and so marks the best cells as the Design view does:
//!   the best unflagged cell in blue, the best cell in ink only where it is another (a flagged
//!   one). Before, the ink ring was drawn over the blue one where they were the same cell; the
//!   note above the map says "best (blue dot)" there (it said "best (ring)").
//! - With the cap, a band cell by the balance whose motion does not converge with two thirds or
//!   half of its harmonics (so the change in H cannot be had) gives as `error_estimate` the
//!   larger gap of a1 and a2 to a bounded simulation from rest at its γ, where it gave `null`
//!   (25 of the 32 × 32 capped map's 1 024 cells, 0.1–0.6 %).
//! - Band figures by multi-harmonic balance with the cap: where the band's best lies in
//!   stick–slip that 81 harmonics do not resolve (p ≈ 8·10⁴ N/m² at γ near 0.05), the value is
//!   the simulation's there, flagged `simulated` (bit 128), where it was `partial` and read off
//!   whichever γ the balance converged at (up to 30 % low). So too where Newton fails on the way
//!   to the tolerance at a band's maximum or end: 40 more cells of the 32 × 32 capped map are
//!   the simulation's, moved by up to 0.67 % to its values (within their former error
//!   estimates, 0.1–2.8 %), and no cell takes more than half a second.
//! - First-harmonic answers (`--solver hb|closed-form`) of `sweep`, `optimize` and the explorer's
//!   readouts carry an `error_estimate` too, where they gave `null`: the motion solved again with 7
//!   harmonics (see "How accurate the curves are"); first-harmonic maps still list none.
//! - Away from a terminal, `map` and `optimize` write a progress line each tenth (after 3 s) or
//!   each minute, with the rate and the time left; `optimize`'s search after its scan, whose length
//!   is not known ahead, a line with its count of evaluations every 10 s.
//! - `simulate` stops a γ after 10⁷ integrator steps (`--max-steps`, about 3 s here), not
//!   converged and saying why. Multi-harmonic band studies trace the band coarsely and keep the
//!   climb's harmonics: cells move by up to 0.5 % (nearer the simulation) and fewer are flagged
//!   `partial`. A long sweep streams its first rows at once (its first ranges are shorter).
//! - New: `runup` (run-up and coast-down, order-tracked, against the steady state), `campbell`
//!   (each order's crossing with the resonance) and the `engine` preset.
//! - `render` shows the progress of its solve on stderr (`render: solving: 40% (6400/16000)`),
//!   as `map` does, after announcing a solve expected to pass 5 s.
//! - New: `tolerance` (see below) and `merge` of its parts (a tolerance part is recognised by
//!   its `kind`; a map's merge is unchanged); `optimize --spread … [--percentile Q] [--samples N]
//!   [--sampling] [--seed]` for the robust optimum, its JSON gaining `robust` (without `--spread`
//!   `optimize` writes what it wrote); `map`, `optimize` and `tolerance` share `--objective`,
//!   which `tolerance` alone takes as a comma-separated list. State files take a `[spread]`
//!   table (`mu = "uniform:25%"`), and links carry it (link version 4, `sp=mu:uniform:25%`;
//!   `link --spread`); a link without one stays version 3.
//!
//! # Synopsis
//!
//! ```text
//! damper-explorer [--present] [--open LINK] [--frame-stats]
//! damper-explorer sweep [--preset NAME] [--set KEY=VALUE]... [--coupling printed|housing]
//!                       [--backbone microslip|capped] [--solver closed-form|hb|mhb]
//!                       [--harmonics H | --mhb-tol TOL]
//!                       [--gamma MIN:MAX:N|G] [--log-gamma] [--format json|csv] [--out FILE]
//!                       [--x-unit gamma|hz|rpm [--order N]]
//! damper-explorer simulate --gamma G|MIN:MAX:N [same parameter flags as sweep] [--log-gamma]
//!                          [--periods-max N] [--max-steps N] [--format json|csv] [--trace FILE.csv]
//!                          [--out FILE]
//! damper-explorer render --out FILE [--format png|svg] [--width W --height H]
//!                        [--plot-only | --view runup|campbell|orders] [--preset NAME] [--gamma G] [--set KEY=VALUE]... [--coupling …]
//!                        [--backbone …] [--solver …] [--harmonics H | --mhb-tol TOL] [--light]
//! damper-explorer render --out FILE --state LINK [--format png|svg] [--width W --height H]
//!                        [--plot-only] [--light]
//! damper-explorer link [--preset NAME] [--set KEY=VALUE]... [--coupling …] [--backbone …]
//!                      [--gamma G] [--solver …] [--harmonics H | --mhb-tol TOL]
//! damper-explorer presets
//! damper-explorer bench [--json] [--only NAME]
//! damper-explorer objectives [--json]
//! damper-explorer map --x KEY=MIN:MAX:N --y KEY=MIN:MAX:N --objective NAME [--band GA:GB | --at G]
//!                     [--log-x] [--log-y] [same parameter flags as sweep]
//!                     [--solver closed-form|hb|mhb] [--harmonics H | --mhb-tol TOL]
//!                     [--format json|csv|png] [--out FILE] [--gpu]
//!                     [--shard K/N [--resume] [--checkpoint-every SECONDS]]
//!                     [--width W --height H] [--contours N] [--dark]
//! damper-explorer merge PARTS... [--format json|csv|png] [--out FILE] [--width W --height H] [...]
//!                       [--allow-versions]
//! damper-explorer merge --check PARTS... [--allow-versions]
//! damper-explorer tolerance --spread KEY=SHAPE:WIDTH... --objective NAME[,NAME...]
//!                   [--band GA:GB | --at G] [parameter and solver flags] [--samples N]
//!                   [--sampling sobol|lhs] [--seed S] [--indices] [--limit NAME<=VALUE]...
//!                   [--envelope N] [--format json|csv|png] [--out FILE] [--shard K/N]
//!                   [--width W --height H] [--dark]
//! damper-explorer optimize ... --spread KEY=SHAPE:WIDTH... [--percentile Q] [--samples N]
//! damper-explorer cluster-script --scheduler slurm|parallel --shards N [--threads T]
//!                                [--time HH:MM:SS] [--binary PATH] [--merged FILE] [map flags]
//! damper-explorer optimize --over KEY=MIN:MAX --objective NAME [--band GA:GB | --at G]
//!                          [same parameter flags as sweep] [--solver …] [--scan N]
//!                          [--scale auto|linear|log] [--format json|csv] [--out FILE]
//! damper-explorer runup --from RPM --to RPM --rate RPM_PER_S (--order N | --engine FILE)
//!                       [--alone] [--coast-down] [same parameter flags as sweep] [--start settled|rest] [--window REVS]
//!                       [--rows-per-rev N] [--samples-per-rev N] [--max-steps N]
//!                       [--format json|csv] [--out FILE]
//! damper-explorer campbell (--orders N,N,… | --engine FILE) [--running MIN:MAX] [--band GA:GB]
//!                          [same parameter flags as sweep] [--solver …] [--out FILE]
//! ```
//!
//! `map`, `merge`, `cluster-script`, `optimize` and `objectives` and their files are documented
//! in `src/io/study_report.rs`, `bench` and its workloads in `src/bench/mod.rs`.
//!
//! # Parameters and solvers
//!
//! - `KEY` is one of `p, mu, c, m0, mm, r, h1, h2, l, d, i1, i2, i3, g`, in SI units (accepted
//!   ranges: model docs §10). A preset sets up a family of curves (`paper`, `fig3`…`fig6`, kept in
//!   `assets/presets.toml`; `engine`: the paper's damper scaled to engine speeds, its curves the
//!   paper's in γ with ω0 = 646.7 rad/s); `--set` then applies to every curve of it. The default γ
//!   grid is
//!   `0.05:5:500`. `--gamma G` with one value is one point.
//! - The default solver is multi-harmonic balance (`mhb`). `--solver closed-form` is the paper's
//!   quartic (`printed` + `microslip` only, Mm ignored: it moves the loop, not the amplitudes;
//!   another combination is an error that names `hb`), `--solver hb` first-harmonic balance (it
//!   refuses a point of the capped backbone with a mean torque, where the discs can ratchet, and
//!   names `mhb`). Multi-harmonic balance: `--harmonics H` keeps exactly the harmonics up to H (1
//!   to 81; odd ones only where Mm = 0, which an even H says on stderr), otherwise H is chosen
//!   per point to `--mhb-tol` (default 10⁻³: the highest two harmonics kept carry less than that
//!   share of the first, and H reaches past the superharmonic resonance the motion's own
//!   stiffness puts at γ_eff/γ, unless that is beyond twice the most allowed: so far below the
//!   resonance the motion is quasi-static and the tail alone decides).
//!
//! # `sweep`: JSON and CSV
//!
//! - JSON: `{"units": {…}, "curves": [{"label", "solver", "params": {KEY: value, …, "coupling",
//!   "backbone"}, "derived": {"eta3", "kappa", "ms", "k", "omega0", "phi_st", …}, "points":
//!   [{"gamma", "solutions": [{"a1", "a2", "phase1", "phase2", "torque_amplitude",
//!   "within_microslip", "stable", …}]}]}]}`. Each solution also carries the amplitudes in radians
//!   (`amp1_rad`, `amp2_rad`), `ms`, the share of the period in gross slip, and the energy per
//!   cycle and mean heat in the discs and in the oil (`energy_discs_j`, `energy_oil_j`,
//!   `heat_discs_w`, `heat_oil_w`), and, from every solver, `residual` (‖F‖ of the equations
//!   solved, over the excitation: every solution reported has ≤ 10⁻⁸), `harmonics` `{"a1": […],
//!   "a2": […]}` (the amplitude of harmonic k over φst at index k; the first-harmonic solvers give
//!   index 1 only), `harmonics_kept` (the highest harmonic solved), `a1_max`, `a2_max` (max |φ|
//!   over the period, over φst) and `drift_per_period` (φ1's net slip per period over φst; 0
//!   without ratcheting), and `error_estimate` (the relative error of a1 and a2 that
//!   the solver estimates: multi-harmonic balance from its change in H, the first-harmonic
//!   solvers by a check with 7 harmonics; see model docs §13). A point without a solution
//!   carries `"why"`. `stable` comes from the slow flow for the first-harmonic solvers and
//!   from Hill's method for multi-harmonic balance (where Hill's method says otherwise,
//!   `true` if a bounded simulation started on the motion settles on it); it is `null` only
//!   where the largest exponent is indistinguishable from zero and that simulation does not
//!   settle. `units` gives the unit of every number ("rad", "N m", "J per cycle", "1
//!   (ω/ω0)" for a pure number, …).
//! - CSV: one row per solution,
//!   `curve,gamma,branch,a1,a2,phase1,phase2,torque_amplitude,within_microslip,stable` (γ, a1, a2
//!   pure numbers, phases in rad, torque in N m). `--x-unit hz` adds the column `f_hz` after
//!   `curve`, `--x-unit rpm --order N` the column `speed_rpm` (the engine speed at which order N
//!   excites the frequency), each curve with its own ω0; without `--x-unit` the CSV is as before.
//!
//! # `simulate`, `render`, `link`
//!
//! - `simulate` integrates the equations of motion from rest until the first-harmonic amplitudes
//!   change by less than 10⁻⁶ per period (at most `--periods-max` periods, 5 000 by default, and
//!   `--max-steps` integrator steps, 10⁷ by default: about 3–4 s a γ on the project's machine;
//!   `converged` says whether it settled, `why` why not). JSON: one object per line, one line per γ: `{"gamma", "a1", "a2",
//!   "phase1", "phase2", "a1_half_peak_to_peak", "a2_half_peak_to_peak", "harmonics": {"a1_h3",
//!   "a1_h5", "a1": […], "a2": […]}, "drift_per_period", "periods", "converged", "hb": {"a1",
//!   "a2"}, "energy_j": {…}, "steps", "events"}`; `hb` is the harmonic-balance answer at the same
//!   γ (the first harmonic's), so the one-harmonic error shows in one line. `--trace` writes the
//!   last period of each γ (`gamma,t,phi1,phi2,torque`). A sweep runs in parallel and shows its
//!   progress on stderr when that is a terminal.
//! - `render` draws the whole explorer offscreen with the same code as the window (the README's
//!   screenshot is `render --preset fig3 --out assets/screenshot.png`); `--plot-only` draws the
//!   resonance plot alone, with its axes, labels and legend; `--format svg` writes the resonance
//!   plot as SVG (no GPU needed): each run of a curve's amplitude one `<path class="series">` (a
//!   curve with one stable branch is one path per amplitude; a jump region's branches and their
//!   dashed unstable runs are paths of their own), the shaded ranges, ticks, titles, end labels
//!   and legend. `--state LINK` draws the state of a link instead of the parameter flags (it
//!   cannot be combined with them): `render --state "$(damper-explorer link --preset fig3 --set
//!   c=2)"` draws what `render --preset fig3 --set c=2` draws. A state whose solve is expected to
//!   take more than 5 s says so on stderr before it starts ("render: solving 12 curve(s) of 20000
//!   points first, of the order of 120 s"; that one took 188 s with the cap and a mean torque).
//!   `--view runup|campbell|orders` draws one pane of the explorer's Engine tab alone (PNG):
//!   the time signal of a run-up through the plot's speeds at the explorer's default rate (the
//!   range in 20 s), the Campbell diagram, or the order map, of the first curve's design under
//!   the illustrative four-cylinder's orders (`assets/engine-4cyl.toml`).
//! - `link` prints the link of the state the flags give (the same flags as `render`, `--gamma`
//!   the selected γ), for scripts and slides. `render` and `link` take the solver flags too, so a
//!   multi-harmonic picture or link is one command.
//!
//! # `runup`
//!
//! The engine's speed ramps from `--from` to `--to` (`--coast-down`: the other way) at `--rate`
//! rpm/s while its order `--order` drives the damper; the response is order-tracked (model:
//! `model::time_domain::runup`): `--rows-per-rev` rows a revolution (1), each over a window of
//! `--window` revolutions (default: as many as keep the speed within 2 % at the lowest speed, 1
//! to 8). `--engine FILE.toml` drives with every order an engine file lists at once (title,
//! origin, `[[order]]` tables of `order`, `torque` [N m], `phase` \[rad\]; at most 8 orders, 64
//! KiB; `assets/engine-4cyl.toml` is an illustrative four-cylinder), each tracked; `--order`
//! then picks the order the rows' a1, a2 report (the file's first by default), and M0 becomes
//! its torque; `--alone` also runs that order alone and adds to the summary `"alone": {"peak":
//! {"a1", "rpm", "time_s"}, "peak_over_alone", "why"}` (the single-order answer a linear
//! analysis would add up, against the order's peak with the others driving too).
//! `--start settled` (the default) holds the first speed until the tracked amplitudes settle;
//! `rest` starts from rest as the ramp begins. At most 10⁶ revolutions; `--max-steps` as
//! `simulate`; progress on stderr as `map`'s. `--trace FILE.csv` also writes the time signal
//! the rows were tracked from, written atomically as the run goes: every sample at constant
//! crank angle along the ramp, `time_s,rpm,phi1_over_phist,phi2_over_phist` (at most 10⁷
//! samples, revolutions × `--samples-per-rev`, refused before any work beyond that).
//!
//! - JSON: `{"params": {…}, "run": {"from_rpm", "to_rpm", "rate_rpm_per_s", "order", "start",
//!   "window_revolutions", "samples_per_revolution", "rows_per_revolution", "engine": null or
//!   {"title", "origin", "orders": [{"order", "amplitude_over_m0", "phase"}]}, "seconds",
//!   "revolutions"}, "rows": [{"time_s",
//!   "rpm", "gamma", "a1", "a2", "a1_half_peak_to_peak", "a2_half_peak_to_peak", "orders":
//!   [{"order", "a1", "a2"}, …]}, …],
//!   "summary": {"rows", "peak": {"a1", "rpm", "time_s"}, "steady_peak": {"a1", "rpm",
//!   "solver"}, "peak_over_steady", "peak_shift_rpm", "settle_revolutions", "settled", "steps",
//!   "events", "why"}}`, the rows streamed as they come. a1, a2: order N's amplitude of φ1, φ2
//!   over φst; the half peak-to-peak over the window's last revolution. `steady_peak`: the
//!   largest a1 of the steady states not known to be unstable over the run's speed range (the
//!   default solver, 400 points, the top by a parabola); `peak_shift_rpm` = the run's peak speed
//!   minus the steady peak's (positive: later in a run-up, earlier in a coast-down).
//! - CSV: `time_s,rpm,gamma,a1,a2,a1_half_peak_to_peak,a2_half_peak_to_peak`, with several
//!   orders then `order_N_a1,order_N_a2` for each; the summary's JSON on stderr after `runup: `.
//!
//! # `campbell`
//!
//! Where each engine order crosses the damper's resonance (`study::campbell`): the a1 peak of
//! the steady curve over `--band` (400 log-spaced points, the default solver) at the order's own
//! torque (`--orders`: the parameters' M0; `--engine`: the file's torques), so the resonance
//! moves with the order's amplitude. JSON: `{"params", "band", "running_rpm", "resonance_hz_band":
//! [min, max] or null, "orders": [{"order", "torque_nm", "resonance_gamma", "resonance_hz",
//! "peak_a1", "crossing_rpm", "in_running_range" (null without --running), "solver"} or
//! {"order", "torque_nm", "why"}]}`. On the engine preset with the illustrative four-cylinder,
//! order 2 at 100 N m crosses at 2 964 rpm (99 Hz), order 4 at 35 N m at 2 520 rpm (168 Hz),
//! order 6 at 12 N m at 2 857 rpm (286 Hz); a slow run-up of each order alone peaks within 1 %
//! of its crossing (`tests/runup.rs`).
//!
//! # `tolerance`
//!
//! The spread of design figures under the parameters' scatter (model:
//! `study::tolerance`). `--spread KEY=SHAPE:WIDTH` (repeatable, each key once): `normal:σ`,
//! `uniform:±half-width`, `lognormal:σ of ln` (the nominal value its median); a width with `%`
//! is relative to the nominal value, else in the key's SI unit (a lognormal's is a fraction
//! either way); every distribution is truncated to the key's accepted range. `--samples N` (2
//! to 65 536, default 256) designs of A, scrambled Sobol' points from `--seed` (1) or a Latin
//! hypercube (`--sampling lhs`); `--indices` adds Saltelli's B and AB designs, N(d + 2) in all.
//! Each figure of `--objective` (and of each `--limit`) is solved by the study's solver for
//! every design.
//!
//! - JSON: the definition (`kind: "tolerance"`, `objectives`, `band`, `solver`, `mhb`,
//!   `params`, `spreads` as canonical texts, `limits`, `samples`, `sampling`, `seed`,
//!   `indices`), then `designs`, `solved`, `figures: [{name, unit, direction, meaning, role
//!   ("objective" or "limit"), nominal, solved, answered, no_answer, flagged (how many samples
//!   carry each flag, by name: `partial`, `gross-slip`, …), mean, std, min, max,
//!   percentiles: {"5", "50", "95"}, histogram: {lo, hi, counts} (32 bins), indices: [{key,
//!   first, first_ci, total, total_ci, rows}]}]`, `limit_probabilities: [{limit, broken,
//!   broken_ci, broken_count, of}]` (the share of answered samples that break it, Wilson's 95 %
//!   interval), `envelope: {curves, gamma, a1: {"5", "50", "95"}, a2: …}` with `--envelope N`
//!   (the first N samples' sweeps over the band, 200 points; the largest state at a γ), and
//!   `reasons: [{row, why}]` (the first 100). The statistics are A's rows alone, so they do not
//!   change with `--indices`.
//! - CSV: one row per design, `row,block,sample,KEY…,FIGURE,FIGURE_flags…` (block A, B or
//!   AB_KEY).
//! - PNG (`--out` needed, a GPU adapter): the first objective's histogram (5, 50, 95 % and the
//!   nominal value marked, a limit on it in red) beside the envelope (with `--envelope`) or the
//!   indices (with `--indices`), `--width` × `--height` (1200 × 500).
//! - `--shard K/N --out PART` computes rows r with r mod N = K − 1 (JSON only, no envelope),
//!   rewriting the part after each batch of at most 512 rows (at most every
//!   `--checkpoint-every` seconds, 5); `--resume` keeps the rows a stopped part holds;
//!   `merge PARTS…` (json or csv) joins them into what the unsharded study writes, bit for bit,
//!   refusing parts of other studies (by the field that differs), repeated, missing or damaged
//!   ones; `merge --check` lists the missing shards and the command that makes them.
//! - `optimize --spread …` optimises `--percentile Q` (default 95 for a figure to minimise, 5 for
//!   one to maximise) of the objective over `--samples` (64) designs about each value instead of
//!   the nominal objective; the JSON gains `robust: {percentile, samples, sampling, seed,
//!   spreads, nominal_optimum, robust_optimum}`, each optimum `{value, objective (at the nominal
//!   design), percentile}`, and `best` and `scan` hold the percentile.
//!
//! # Exit codes and files
//!
//! - 0 on success. Bad input (unknown key, malformed or non-finite value, a value out of its
//!   range, an empty γ range, an unwritable `--out`, an unknown unit or engine order, a refused
//!   link, `--state` with parameter flags, no steady state: a mean torque at or beyond the slip
//!   torque) exits with status 2 and one line on stderr, before any work (`--open` before the
//!   window opens). A failure while running exits 1 (so does the explorer without a display or a
//!   GPU adapter); a reader that closed standard output, 141 (as SIGPIPE would, no message).
//! - `--out` is written atomically (temporary file and rename). `--out`, `--trace` and the
//!   exports follow a symbolic link (up to 40 levels) and replace its final target atomically (a
//!   temporary file beside the target, renamed over it); the link stays a link, and a dangling
//!   link creates the file it names. A folder, a device, a FIFO or a socket is refused.
//! - Progress of `map` and of `optimize`'s scan goes to stderr: on a terminal one line redrawn
//!   at each percent; elsewhere (a batch job's log) a line at each tenth or each minute, once the
//!   run has lasted 3 s. `optimize`'s search (the optima refined from the scan's brackets; how
//!   many evaluations it takes is not known ahead) counts its evaluations: on a terminal
//!   redrawn at each, elsewhere a line every 10 s, 3 s after the search began.
//!
//! # Robustness
//!
//! What the robustness tests try and what they find (`cargo test --release`; the property
//! tests' seeds are fixed, `DAMPER_FUZZ_CASES=N` multiplies their counts), measured on the
//! project's 2-core machine with the release build:
//!
//! - Random parameter sets: 252 sets, drawn over the accepted range and over the whole box key by
//!   key, each with every coupling × backbone × solver (closed form, first-harmonic,
//!   multi-harmonic with H = 3, and with H per point on 12): 7 104 solves at one γ and over short
//!   sweeps.
//! - Answers cross-checked: 1 000 sets: the closed form's roots against the quartic's companion
//!   matrix and first-harmonic balance (596 compared, 109 skipped near a fold, the rest refused by
//!   name); 60 simulations within their step budget.
//! - Parsers: 1 500 random byte strings (each through the state file, preset and link parsers),
//!   1 500 random state files, 1 000 random preset files, 2 000 random links, files above 1 MiB.
//! - Command lines: 16 inputs the issue named (hangs, wrong answers, messages), 20 ends of the
//!   accepted ranges (4 models × 5), 11 hostile outputs (device, folder, FIFO, missing folder,
//!   links, one file twice, SIGTERM and SIGINT mid-write), housing at the largest C, capped with
//!   a mean torque, no display.
//! - Hangs: 0 (every solve under a 2 s tripwire, every command under its deadline).
//! - Silent wrong answers: 0 (every reported solution verified by its residual; a point without
//!   one says why).
//! - Damaging writes: 0 (refused with exit 2 before any work, or written atomically; no temporary
//!   left).
//! - Peak memory, `sweep --gamma 0.05:5:1000000 --preset fig3`: 8.6 MB maximum resident
//!   (`/usr/bin/time -v`; 7.6 MB for a one-point sweep); it streams 3.8 GB of JSON in 37 s, the
//!   CSV in 7.6 s.
//! - The explorer's memory over the offscreen soak: −10.7 MB over 10 000 frames (peak 135 MB),
//!   +5.2 MB over CI's 1 000; the limit is 20 MB; no GPU error.
//! - Longest accepted input: one point: about 0.35 s, multi-harmonic balance with H per point
//!   where a point needs the most harmonics allowed, 81 (an 11-point sweep of such points about
//!   1 s, under the property test's 2 s a point); γ = 10⁻⁴ with the robustness test's extreme set
//!   takes 7 ms (0.8 s while a resonant harmonic beyond twice the most allowed was still
//!   pursued); a point where Newton cannot close, 2.2 s before its bounds, takes 0.5 s; the
//!   slowest in the other property runs 0.41 s. A whole input grows with its grid: `sweep
//!   --backbone capped --set mm=30 --gamma 0.05:5:1000000` (multi-harmonic by default there)
//!   takes about 35 min, from 4.1 s for 2 000 points; its first point is out after 0.52 s (the
//!   first chunk of a multi-harmonic sweep over 512 points is one point; it was 10.6 s, 128
//!   points of up to 0.5 s each at γ ≈ 0.05).
//! - Stability verdicts: `null` where neither Hill's method nor the bounded check can tell: the
//!   slow ring of l = 10⁻⁴, d = 2 and the paper's data at γ = 10³, 10⁴, where a slow mode beats
//!   without growing (tested against 1 000-period simulations).
//! - Negligible mean torque: a mean torque on the discs below 10⁻⁹ of their slip torque counts
//!   as none: the capped backbone answers every point of gross slip with Mm = 10⁻³⁰⁰ … 10⁻⁹ N m
//!   as with Mm = 10⁻⁶ (to 10⁻³).
//!
//! # Budgets
//!
//! What bounds each accepted input, and what it costs (CPU seconds, user + system, of the
//! release build on the project's 2-core machine, 2026-12-24, the other core busy):
//!
//! - Counts are capped where they are parsed: γ grids 10⁶ points (`GammaGrid::MAX_POINTS`),
//!   maps 512 × 512 cells, `optimize --scan` 10⁵, shards 4096, the explorer's families 12
//!   curves of 20 000 points, `simulate --max-steps` 10¹⁰.
//! - A γ point: the closed form 0.02 µs (a quartic's roots); first-harmonic balance 3 µs
//!   (continuation with capped steps and Newton iterations); multi-harmonic balance 0.13 ms on
//!   the paper's data (`sweep --gamma 0.05:5:100000`: 12.6 s, its CSV included), at most
//!   H = 81 harmonics and a bounded Newton: the dearest point found, H = 81 with the cap, the
//!   housing coupling and Mm = 45 N m at γ = 0.05, 0.73 s and "no steady state" with the
//!   reason. The property tests (`tests/robustness.rs`) hold every point of their random sets
//!   (over the accepted ranges, and key by key over the whole box) under a 2 s tripwire, and a
//!   multi-harmonic point with H chosen per point under 20 s alone (2 s within a short sweep).
//! - A γ of `simulate`: 1.5 ms at γ = 0.9 from rest; the step budget (`--max-steps`, 10⁷ by
//!   default) stops a run at about 3 s: p = 10⁸, μ = 2 at γ = 0.3, where the friction chatters,
//!   2.7 s and its reason.
//! - `sweep`: the points' sum over both cores, streamed (the first rows within a second):
//!   10⁵ points of the paper's data 12.6 s, by `hb` or the closed form 3.1–3.2 s (the output's
//!   formatting); the cap with Mm = 30 N m, 2 000 points 3.3 s, so about 30 min at 10⁶.
//! - `map`: a band study a cell (a trace of the band by the cell's solver): 8 × 8 cells with
//!   the cap by `hb` 0.64 s; 32 × 32 by multi-harmonic balance 18–21 s on one thread (`bench`'s
//!   `map_mhb_32`), a 512 × 512 one about 1.3 h (a shard of 256: 18.1 s), with progress, and
//!   shards to spread it (`cluster-script`).
//! - `optimize`: the scan's points and the refinement, each a band study or a point:
//!   work-discs at γ = 0.3 with the cap 0.05 s by default, 1.0 s with `--scan 100000 --solver
//!   hb`; a band study with the cap and a mean torque is dear: peak-a1 over Mm = 1…2 N m with
//!   `--scan 3` takes 15.4 s, about 5 s a scan point, with progress.
//! - `tolerance`: one band or point study a sample (× (keys + 2) with `--indices`), at most
//!   65 536 samples: 256 samples of work-discs at one γ with four spreads 0.5 s; 1 024 of peak
//!   a1 over the band with the cap about 24 s (12.1 s on both cores, `bench`'s
//!   `tolerance_1024`), 64 times that at 65 536, with progress and shards.
//! - `runup`: at most 10⁶ revolutions and the step budget: the bench's 50 s run-up 0.26 s, at
//!   most about 3 s (`--max-steps`); `--rows-per-rev 64` tracks 64 times the rows (18.7 s for
//!   that run; its order map keeps at most 20 000 of them).
//! - `render`: the state's curves (`app::solve::expected_seconds` estimates them first and a
//!   solve over 5 s is announced, then shown by a progress bar): the paper's data 0.2 s; 12
//!   curves of 20 000 points with the cap and Mm = 10 N m, the largest the state accepts, 188 s.

mod bench;
mod campbell;
mod campbell_png;
mod cluster_script;
mod engine_png;
mod engine_sweep;
mod link;
mod map;
mod map_png;
mod merge;
mod objectives;
mod optimize;
mod render;
mod resume;
mod runup;
mod runup_png;
mod simulate;
mod study_args;
mod sweep_cmd;
mod tolerance;
mod tolerance_png;

pub use bench::BenchArgs;
pub use link::LinkArgs;
pub use map::MapArgs;
pub use map_png::PictureArgs;
pub use merge::MergeArgs;
pub use objectives::ObjectivesArgs;
pub use optimize::OptimizeArgs;
pub use render::RenderArgs;
pub use simulate::{SimulateArgs, hb_reference};
pub use study_args::StudyArgs;
pub use sweep_cmd::SweepArgs;

use clap::{Args, Parser, Subcommand};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::io::files::AtomicFile;
use crate::model::grid::CurveSpec;
use crate::model::{Backbone, Coupling, DamperParams, ModelError};
use crate::study::sweep;

#[derive(Parser, Debug)]
#[command(
    name = "damper-explorer",
    version,
    about = "Z. Skup's frictional torsion damper: resonance curves, hysteresis, simulation"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Open the window in presentation mode (full screen, large type, the guided tour).
    #[arg(long)]
    pub present: bool,
    /// Open the window on the state of a link (see `link`).
    #[arg(long, value_name = "LINK")]
    pub open: Option<String>,
    /// On closing the window, print its frame rate and the work of a frame (median, 95th
    /// percentile) to stderr: whether the work or the window's pacing limits it.
    #[arg(long)]
    pub frame_stats: bool,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Steady-state resonance curves over a γ grid, as JSON or CSV.
    Sweep(SweepArgs),
    /// Integrate the equations of motion from rest to steady state at one γ or a sweep.
    Simulate(SimulateArgs),
    /// Run the engine up (or coast it down) through a speed range at a constant rate: the
    /// order-tracked response, against the steady state.
    Runup(runup::RunUpArgs),
    /// Where each engine order crosses the damper's resonance (the Campbell diagram's
    /// numbers), at each order's own torque, against the running range.
    Campbell(campbell::CampbellArgs),
    /// Render the whole explorer (or its resonance plot) offscreen to a PNG, with the window's code.
    Render(RenderArgs),
    /// Print the link of the state the parameter flags give (open it with --open LINK).
    Link(LinkArgs),
    /// List the built-in presets.
    Presets,
    /// Run the standard workloads and print each median time.
    Bench(BenchArgs),
    /// List the design objectives (name, unit, direction, meaning) and a map's flags.
    Objectives(ObjectivesArgs),
    /// An objective over a grid of two parameters (JSON, CSV or PNG); --shard K/N for one share.
    Map(MapArgs),
    /// Join the partial files of `map --shard K/N` into the whole map (--check: what is there).
    Merge(MergeArgs),
    /// Print a script that computes a map in shards with Slurm or GNU parallel, and merges it.
    ClusterScript(cluster_script::ClusterArgs),
    /// The best value of one parameter for an objective, every local optimum, and the scan.
    Optimize(OptimizeArgs),
    /// The spread of design figures under the parameters' scatter: percentiles, histograms,
    /// the probability of breaking limits, Sobol' indices; --shard K/N for one share.
    Tolerance(tolerance::ToleranceArgs),
}

/// Parameter flags shared by every command that solves.
#[derive(Args, Debug, Clone, Default)]
pub struct ParamArgs {
    /// A preset from assets/presets.toml (paper, fig3, fig4, fig5, fig6, engine).
    #[arg(long)]
    pub preset: Option<String>,
    /// Override a parameter for every curve, SI units: p, mu, c, m0, mm, r, h1, h2, l, d, i1, i2, i3, g.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// printed (the paper's eq. 2.1) or housing (oil between housing and ring).
    #[arg(long)]
    pub coupling: Option<String>,
    /// microslip (the paper's) or capped (gross slip at Ms).
    #[arg(long)]
    pub backbone: Option<String>,
}

/// A failure of a command: bad input (exit 2), a failure while running (exit 1), or a reader
/// that closed our standard output (exit 141, as SIGPIPE would, and no message).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error("{0}")]
    Input(String),
    #[error("{0}")]
    Run(String),
    #[error("standard output was closed")]
    BrokenPipe,
}

impl CliError {
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Run(_) => 1,
            CliError::BrokenPipe => 141,
        }
    }

    /// A failed write of results.
    pub fn from_write(e: std::io::Error) -> CliError {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            CliError::BrokenPipe
        } else {
            CliError::Run(format!("cannot write the results: {e}"))
        }
    }
}

impl From<ModelError> for CliError {
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::NoSolution(_) => CliError::Run(e.to_string()),
            _ => CliError::Input(e.to_string()),
        }
    }
}

/// The output format of a command that writes results.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Json,
    Csv,
}

impl Format {
    pub fn parse(s: &str) -> Result<Format, CliError> {
        match s {
            "json" => Ok(Format::Json),
            "csv" => Ok(Format::Csv),
            _ => Err(CliError::Input(format!(
                "unknown format '{s}' (allowed: json, csv)"
            ))),
        }
    }
}

impl ParamArgs {
    /// The paper's data, then the variant switches, then the preset's family, then `--set`.
    pub fn curves(&self) -> Result<Vec<CurveSpec>, CliError> {
        let mut base = DamperParams::default();
        if let Some(c) = &self.coupling {
            base.coupling = c.parse::<Coupling>()?;
        }
        if let Some(b) = &self.backbone {
            base.backbone = b.parse::<Backbone>()?;
        }
        let preset = sweep::preset(self.preset.as_deref().unwrap_or("paper"))?;
        let curves = preset.curves(&base, &self.set)?;
        // a narrowed input is said, not silently taken
        let keys: Vec<&str> = self
            .set
            .iter()
            .filter_map(|s| s.split_once('=').map(|(k, _)| k.trim()))
            .collect();
        for (i, k) in keys.iter().enumerate() {
            if keys[..i].contains(k) && !keys[i + 1..].contains(k) {
                eprintln!("note: --set {k} is given more than once; the last value is used");
            }
        }
        Ok(curves)
    }

    /// The design before any family: the paper's data, the variant switches, the preset's own
    /// parameters, then `--set` (what the explorer's sliders show).
    pub fn base(&self) -> Result<DamperParams, CliError> {
        let mut base = DamperParams::default();
        if let Some(c) = &self.coupling {
            base.coupling = c.parse::<Coupling>()?;
        }
        if let Some(b) = &self.backbone {
            base.backbone = b.parse::<Backbone>()?;
        }
        let mut base = sweep::preset(self.preset.as_deref().unwrap_or("paper"))?.base(&base)?;
        for a in &self.set {
            base.apply_assignment(a)?;
        }
        base.validate()?;
        Ok(base)
    }

    /// The single parameter set of a command that takes one (the first curve of a family).
    /// The design as a picture's title names it: the preset (or the paper's data) and `--set`.
    pub fn label(&self) -> String {
        let mut s = match &self.preset {
            Some(name) => format!("preset {name}"),
            None => "the paper's data".into(),
        };
        for a in self.set.iter().chain(&self.backbone).chain(&self.coupling) {
            s.push_str(&format!(", {a}"));
        }
        s
    }

    pub fn single(&self) -> Result<DamperParams, CliError> {
        let curves = self.curves()?;
        if curves.len() > 1 {
            eprintln!(
                "note: this command takes one parameter set: the preset's first curve, {}",
                curves[0].label
            );
        }
        curves
            .first()
            .map(|c| c.params)
            .ok_or_else(|| CliError::Input("the preset has no curves".into()))
    }
}

/// Where a command's results go: standard output, or a file written atomically. Opened before
/// any work, so a path that cannot be written is refused first.
pub enum Output {
    Stdout(std::io::BufWriter<std::io::Stdout>),
    File(AtomicFile),
}

impl Output {
    pub fn open(path: Option<&Path>) -> Result<Output, CliError> {
        match path {
            None => Ok(Output::Stdout(std::io::BufWriter::new(std::io::stdout()))),
            Some(p) => AtomicFile::create(p)
                .map(Output::File)
                .map_err(|e| CliError::Input(e.to_string())),
        }
    }

    /// Writes one line of a streamed result and flushes it, so that a reader of a long run
    /// sees each as it comes; the first failure is kept in `written` and ends the stream.
    pub fn stream(
        &mut self,
        line: &str,
        written: &mut Result<(), CliError>,
    ) -> std::ops::ControlFlow<()> {
        match self
            .write_all(line.as_bytes())
            .and_then(|_| self.flush())
            .map_err(CliError::from_write)
        {
            Ok(()) => std::ops::ControlFlow::Continue(()),
            Err(e) => {
                *written = Err(e);
                std::ops::ControlFlow::Break(())
            }
        }
    }

    /// Flushes standard output, or renames the file into place.
    pub fn finish(self) -> Result<(), CliError> {
        match self {
            Output::Stdout(mut w) => w.flush().map_err(CliError::from_write),
            Output::File(f) => f.commit().map_err(|e| CliError::Run(e.to_string())),
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Output::Stdout(w) => w.write(buf),
            Output::File(f) => f.write(buf),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Output::Stdout(w) => w.flush(),
            Output::File(f) => f.flush(),
        }
    }
}

/// Writes `text` to `out` atomically, or to standard output.
pub fn emit(out: Option<&PathBuf>, text: &str) -> Result<(), CliError> {
    let mut o = Output::open(out.map(PathBuf::as_path))?;
    o.write_all(text.as_bytes()).map_err(CliError::from_write)?;
    o.finish()
}

pub fn presets() -> Result<(), CliError> {
    let mut text = String::new();
    for p in sweep::presets()? {
        let family = match (&p.vary, p.values.is_empty()) {
            (Some(k), false) => format!(
                "{k} ∈ {{{}}}",
                p.values
                    .iter()
                    .map(|v| v.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            _ => "one curve".to_string(),
        };
        text.push_str(&format!("{:<6} {}  ({family})\n", p.name, p.title));
    }
    emit(None, &text)
}

/// Runs one parsed command line.
pub fn run(command: &Command) -> Result<(), CliError> {
    match command {
        Command::Sweep(a) => match &a.engine {
            Some(engine) => engine_sweep::run(a, engine),
            None => sweep_cmd::run(a),
        },
        Command::Simulate(a) => simulate::run(a),
        Command::Runup(a) => runup::run(a),
        Command::Campbell(a) => campbell::run(a),
        Command::Render(a) => render::run(a),
        Command::Link(a) => link::run(a),
        Command::Presets => presets(),
        Command::Bench(a) => bench::run(a),
        Command::Objectives(a) => objectives::run(a),
        Command::Map(a) => map::run(a),
        Command::Merge(a) => merge::run(a),
        Command::ClusterScript(a) => cluster_script::run(a),
        Command::Optimize(a) => optimize::run(a),
        Command::Tolerance(a) => tolerance::run(a),
    }
}

/// Words for a POSIX shell: each quoted where it holds anything but letters, digits and
/// `_./:=,+-@%`.
pub fn shell_words(words: &[String]) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "_./:=,+-@%".contains(c);
    words
        .iter()
        .map(|w| match !w.is_empty() && w.chars().all(safe) {
            true => w.clone(),
            false => format!("'{}'", w.replace('\'', r"'\''")),
        })
        .collect::<Vec<_>>()
        .join(" ")
}
