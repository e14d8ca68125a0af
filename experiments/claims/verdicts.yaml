# Issue 26's verdicts across experiments: each row sets one run's arm
# against another's, on one held-out protocol (`gaitlab compare` refuses
# two runs whose `evaluation` sections differ), read at the same point:
# the final held-out evaluation, or `at_steps` (the first evaluation at or
# after it). Regenerate with
#   cargo run --release -- compare experiments/claims/verdicts.yaml
# REPRODUCTION.md's claims table cites docs/results/claims/verdicts.md.
out: docs/results/claims/verdicts
comparisons:
  # Block e: the ES scored on 4 starts (sweep_es_starts) against the
  # sweep's one start; the same seeds, the same older protocol (the last ES
  # phase before the final evaluation on both sides).
  - question: "e: does scoring the ES on 4 starts let EEPPO walk?"
    a: {run: docs/results/sweep_es_starts, arm: eeppo}
    b: {run: docs/results/sweep, arm: eeppo}
  # Block a: the learning rate not annealed, against the sweep's annealed
  # one, per arm (block a keeps the ES out of the last 50 k steps; the
  # fixed FTG has no ES, so for it the protocols are one).
  - question: "a: does EEPPO walk when PPO's learning rate is not annealed away?"
    a: {run: docs/results/claims/a_no_anneal, arm: eeppo}
    b: {run: docs/results/sweep, arm: eeppo}
  - question: "a: and the fixed FTG?"
    a: {run: docs/results/claims/a_no_anneal, arm: ppo_fixed_ftg}
    b: {run: docs/results/sweep, arm: ppo_fixed_ftg}
  - question: "a: without annealing, does the ES raise the chance of a gait over the fixed FTG?"
    a: {run: docs/results/claims/a_no_anneal, arm: eeppo}
    b: {run: docs/results/claims/a_no_anneal, arm: ppo_fixed_ftg}
  # Block a's control: the fixed FTG trained from the held-out start
  # distribution, as the ES sees perturbed starts.
  - question: "a, control: does the fixed FTG trained from perturbed starts still beat EEPPO?"
    a: {run: docs/results/claims/a_no_anneal, arm: eeppo}
    b: {run: docs/results/claims/a_control_starts, arm: ppo_fixed_ftg}
  - question: "a, control: do perturbed training starts change the fixed FTG?"
    a: {run: docs/results/claims/a_control_starts, arm: ppo_fixed_ftg}
    b: {run: docs/results/claims/a_no_anneal, arm: ppo_fixed_ftg}
  # Block b: the paper's eq. 5-8 reward at 1 M (the sweep's eq. 5-8 block
  # ran 300 k), EEPPO against the fixed FTG in one run (issue 26's
  # protocol: the ES out of the last 50 k steps).
  - question: "b: on eq. 5-8 at 1 M, does the ES raise the chance of a gait over the fixed FTG?"
    a: {run: docs/results/claims/b_paper_1m, arm: eeppo}
    b: {run: docs/results/claims/b_paper_1m, arm: ppo_fixed_ftg}
  # Block c: ETG-RL's ES (its descent fit, the paper's 50 samples), against
  # the sweep's ES at the same point of the schedule (950 k: ES phases at
  # 100 k-900 k, 50 k PPO steps after the last) and against the sweep's
  # fixed FTG at the end.
  - question: "c: does ETG-RL's ES (descent fit, 50 samples) do better than the sweep's ES?"
    a: {run: docs/results/claims/c_etg_es, arm: eeppo}
    b: {run: docs/results/sweep, arm: eeppo}
    at_steps: 950000
  - question: "c: does EEPPO with ETG-RL's ES match the fixed FTG?"
    a: {run: docs/results/claims/c_etg_es, arm: eeppo}
    b: {run: docs/results/sweep, arm: ppo_fixed_ftg}
  # Block d: the paper's budget, 8 M learner steps, in one run (seeds 1-4
  # queued; issue 26's protocol).
  - question: "d: at the paper's 8 M, does the ES raise the chance of a gait over the fixed FTG?"
    a: {run: docs/results/claims/d_long, arm: eeppo}
    b: {run: docs/results/claims/d_long, arm: ppo_fixed_ftg}
  # The sweep's own verdict, for the claims table's row beside these.
  - question: "sweep: does the FTG with ES raise the chance of a gait over the fixed FTG (x5, 1 M)?"
    a: {run: docs/results/sweep, arm: eeppo}
    b: {run: docs/results/sweep, arm: ppo_fixed_ftg}
  # Block f, the mechanism (issue 26, deliverable 3), in progress: EEPPO
  # at the sweep's settings with issue 26's protocol and a change to its
  # ES (or, f_refit, to what follows each phase). Against the sweep's EEPPO at 950 k learner steps, where both have
  # had ES phases at 100 k-900 k and 50 k PPO steps since the last (the
  # sweep's final evaluation follows an ES phase, f's does not); against
  # the sweep's fixed FTG at the end (it has no ES: one protocol).
  - question: "f, random: does a generator moved as far but at random lose as much as the ES?"
    a: {run: docs/results/claims/f_random, arm: eeppo}
    b: {run: docs/results/sweep, arm: eeppo}
    at_steps: 950000
  - question: "f, margin: does a 10 % acceptance margin over 4 starts do better than the ES?"
    a: {run: docs/results/claims/f_margin, arm: eeppo}
    b: {run: docs/results/sweep, arm: eeppo}
    at_steps: 950000
  - question: "f, stop: does stopping the ES once half the held-out starts succeed do better than the ES?"
    a: {run: docs/results/claims/f_stop, arm: eeppo}
    b: {run: docs/results/sweep, arm: eeppo}
    at_steps: 950000
  - question: "f, refit: does refitting the critic after each phase do better than the ES?"
    a: {run: docs/results/claims/f_refit, arm: eeppo}
    b: {run: docs/results/sweep, arm: eeppo}
    at_steps: 950000
  - question: "f, random: against the fixed FTG"
    a: {run: docs/results/claims/f_random, arm: eeppo}
    b: {run: docs/results/sweep, arm: ppo_fixed_ftg}
  - question: "f, margin: does EEPPO with the margin match the fixed FTG?"
    a: {run: docs/results/claims/f_margin, arm: eeppo}
    b: {run: docs/results/sweep, arm: ppo_fixed_ftg}
  - question: "f, stop: does EEPPO with the ES stopped at success match the fixed FTG?"
    a: {run: docs/results/claims/f_stop, arm: eeppo}
    b: {run: docs/results/sweep, arm: ppo_fixed_ftg}
  - question: "f, refit: does EEPPO with the critic refitted match the fixed FTG?"
    a: {run: docs/results/claims/f_refit, arm: eeppo}
    b: {run: docs/results/sweep, arm: ppo_fixed_ftg}
  # f_refit's control: the same jobs with the ES's placebo (nothing moves;
  # without the refit the placebo learns bit for bit the fixed FTG's).
  - question: "f, refit placebo: does the refit alone cost the fixed FTG its walk?"
    a: {run: docs/results/claims/f_refit_placebo, arm: eeppo}
    b: {run: docs/results/sweep, arm: ppo_fixed_ftg}
  - question: "f, refit against its placebo: with the critic refitted, does the moving ES cost the walk?"
    a: {run: docs/results/claims/f_refit, arm: eeppo}
    b: {run: docs/results/claims/f_refit_placebo, arm: eeppo}
# Each ES phase's PPO stretch against a fixed FTG of another run over the
# same learner steps (the same seed's fixed FTG learns what the ES arm
# learns until its first ES phase), split by whether the phase moved the
# generator.
phases:
  - question: "e: with the ES scored on 4 starts, does the PPO stretch after a phase still lose ground, and more after a move?"
    es: {run: docs/results/sweep_es_starts, arm: eeppo}
    fixed: {run: docs/results/sweep, arm: ppo_fixed_ftg}
  - question: "f, random: does the stretch after a random move lose ground?"
    es: {run: docs/results/claims/f_random, arm: eeppo}
    fixed: {run: docs/results/sweep, arm: ppo_fixed_ftg}
  - question: "f, margin: and after a move the margin let through, against a phase that moved nothing?"
    es: {run: docs/results/claims/f_margin, arm: eeppo}
    fixed: {run: docs/results/sweep, arm: ppo_fixed_ftg}
  - question: "f, stop: the stretches while the ES still runs"
    es: {run: docs/results/claims/f_stop, arm: eeppo}
    fixed: {run: docs/results/sweep, arm: ppo_fixed_ftg}
  - question: "f, refit: with the critic refitted after each phase, does the stretch after it still lose ground?"
    es: {run: docs/results/claims/f_refit, arm: eeppo}
    fixed: {run: docs/results/sweep, arm: ppo_fixed_ftg}
# The critic's staleness after an ES phase that moved the generator
# against after one that moved nothing: f_refit against the same jobs with
# the ES's placebo (f_refit_placebo), both refitting after every phase,
# paired by seed (the first phase matched: the jobs are one to there).
refits:
  - question: "f, refit: does a phase that moves the generator leave the critic staler than one that moves nothing?"
    moved: {run: docs/results/claims/f_refit, arm: eeppo}
    unmoved: {run: docs/results/claims/f_refit_placebo, arm: eeppo}
# Held-out success over training, a line per arm (docs/results/claims/figures/).
curves:
  - name: f_mechanism
    title: "Block f: EEPPO's ES changed, against the sweep's EEPPO and fixed FTG"
    lines:
      - {label: "sweep eeppo", run: docs/results/sweep, arm: eeppo}
      - {label: "sweep ppo_fixed_ftg", run: docs/results/sweep, arm: ppo_fixed_ftg}
      - {label: "f_random eeppo", run: docs/results/claims/f_random, arm: eeppo}
      - {label: "f_margin eeppo", run: docs/results/claims/f_margin, arm: eeppo}
      - {label: "f_stop eeppo", run: docs/results/claims/f_stop, arm: eeppo}
      - {label: "f_refit eeppo", run: docs/results/claims/f_refit, arm: eeppo}
      - {label: "f_refit_placebo eeppo", run: docs/results/claims/f_refit_placebo, arm: eeppo}
