"""Issue 31's nine realistic mutations, made one at a time in a checkout nobody edits (a `git
worktree` of the commit), each run against the test files that guard it; every file is restored
after its mutant. `python3 ci/nine_mutations.py WORKTREE [ROW ...]` prints, per row, CAUGHT with
the failing tests, SURVIVED, or DID NOT BUILD. A failing guard fails the whole suite."""
import subprocess, sys, re
ROOT = sys.argv[1] if len(sys.argv) > 1 else sys.exit(__doc__)
rows = [
 ("core/src/metrics.rs", "if k >= self.tail_start {", "if k > self.tail_start {", "tail window k >= tail_start -> k > tail_start", ["metrics"]),
 ("src/parity/first_run.rs", "Ok(id) => id.hash,", "Ok(_) => format!(\"{:0>24}\", arm.robot.name),", "first-run cache key: identity -> the robot's name", ["issue_content_identity", "first_run_parity"]),
 ("src/compare.rs", "metrics::improvement(ann.settle_s.mean[j], nn.settle_s.mean[j])", "metrics::improvement(nn.settle_s.mean[j], ann.settle_s.mean[j])", "improvement's two arguments swapped", ["claims", "metrics", "reports"]),
 ("core/src/log/run_log.rs", "e: r.error_of(i),", "e: r.measured.q[i] - r.reference.q[i],", "logged e: true error -> measured", ["log_tape", "mcap_log"]),
 ("core/src/chain/weld.rs", "let v = 0.0f64.clamp(lo, hi);", "let v = lo;", "weld at 0 or the nearer limit -> always the lower limit", ["chain", "chain_gripper", "chain_tip", "urdf_limits", "chain_root"]),
 ("src/resolve.rs", "let centre_given = matches!(&s.reference, Some(Reference::Sines(x)) if x.center.is_some());", "let centre_given = s.reference.is_some();", "a partial reference skips the singular-centre rule", ["singular_reference"]),
 ("core/src/controller/nominal.rs", "let (m, b) = dynamics::mass_and_bias(&c.model, &mut c.data, q.as_slice(), qd.as_slice());", "let (m, b) = dynamics::mass_and_bias(&c.model, &mut c.data, q.as_slice(), &vec![0.0; qd.len()]);", "chain nominal's mass_and_f at q' = 0 (Coriolis dropped)", ["chain_closed_loop", "model"]),
 ("core/src/dynamics/plant.rs", "- self.model.friction[i] * (v / DRY_FRICTION_V0).tanh();", "- 0.5 * self.model.friction[i] * (v / DRY_FRICTION_V0).tanh();", "the twin's dry friction x 0.5", ["dynamics", "parity", "chain_engine_parity", "model"]),
 ("src/compare/types.rs", "&& self.ci95[j][1] < 0.0", "&& self.ci95[j][0] < 0.0", "a claim decided on the interval's lower end", ["claims"]),
]
only = [int(a) for a in sys.argv[2:]]
for n, (f, old, new, what, tests) in enumerate(rows, 1):
    if only and n not in only: continue
    p = f"{ROOT}/{f}"
    s = open(p).read()
    assert s.count(old) >= 1, (f, old, s.count(old))
    open(p, 'w').write(s.replace(old, new, 1))  # the first occurrence (mass_and_f's, in nominal.rs)
    try:
        args = ["cargo", "test", "--release", "--no-fail-fast"] + sum([["--test", t] for t in tests], [])
        r = subprocess.run(args, cwd=ROOT, capture_output=True, text=True)
        out = r.stdout + r.stderr
        if "error[E" in out or "could not compile" in out:
            print(f"{n}. {what}: DID NOT BUILD"); print(out[-2000:]); continue
        failed = re.findall(r"^test (\S+) \.\.\. FAILED", out, re.M)
        msgs = re.findall(r"panicked at [^\n]*\n([^\n]*)", out)
        print(f"{n}. {f}: {what}: {'CAUGHT by ' + ', '.join(failed) if failed else 'SURVIVED'}")
        if msgs: print("     first message:", msgs[0][:240])
        sys.stdout.flush()
    finally:
        open(p, 'w').write(s)
