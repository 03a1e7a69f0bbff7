# Bad command-line values and environment settings, and the one-line error each
# must give (exit 2, no traceback, nothing written). args: what follows
# `lera-flow`; env: extra environment variables; message: fragments of stderr's
# first line.
- {args: [run, --budget, "-1"], message: ["--budget -1.0", "greater than or equal to 0"]}
- {args: [run, --budget, nan], message: ["--budget nan", "finite number"]}
- {args: [run, --timeout, "0"], message: ["--timeout 0.0", "greater than 0"]}
- {args: [run, --retries, "-1"], message: ["--retries -1", "greater than or equal to 0"]}
- {args: [run, --retries, "1000"], message: ["--retries 1000", "less than or equal to 20"]}
- {args: [run, --max-concurrency, "0"], message: ["--max-concurrency 0", "greater than or equal to 1"]}
- {args: [run, --max-replans, "-1"], message: ["--max-replans -1", "greater than or equal to 0"]}
- {args: [run, --checker-flip-p, "1.5"], message: ["--checker-flip-p 1.5", "less than or equal to 1"]}
- {args: [run, --jobs, "0"], message: ["--jobs 0", "greater than or equal to 1"]}
- {args: [run, --runs, "0"], message: ["--runs 0", "greater than or equal to 1"]}
- {args: [run, --runs, "1000000000"], message: ["--runs 1000000000", "less than or equal to 100000"]}
- {args: [run, --runs, "20000", --pipeline, lera, ra, baseline, --model, reference], message: ["600,000 episodes", "limit is 100,000"]}
- {args: [run, --tasks, "11-20"], message: ["--tasks: no task in 11-20"]}
- {args: [run, --env-opt, drop_probablity=1], message: ["no option 'drop_probablity'", "did you mean 'drop_probability'"]}
- {args: [run, --env-opt, drop_probability=2], message: ["--env-opt drop_probability=2", "less than or equal to 1"]}
- {args: [run, --agent-opt, oracle_policy=halt], message: ["--agent-opt oracle_policy=halt", "'stop' or 'skip'"]}
- {args: [run, --env, tabeltop], message: ["unknown environment 'tabeltop'", "did you mean 'tabletop'"]}
- {args: [run], env: {LERA_FLOW_CACHE: bogus}, message: ["LERA_FLOW_CACHE", "bogus", "'live', 'record', 'replay' or 'off'"]}
- {args: [replan, --instruction, x, --plan, "done()", --timeout, "-3"], message: ["--timeout -3.0", "greater than 0"]}
- {args: [validate, tests/bad_inputs/cli/huge_seed.yaml], message: ["huge_seed.yaml:6:22", "too large to read"]}
- {args: [run, --tasks, "1", "2"], message: ["lera-flow run: error: unrecognized arguments: 2", "--tasks takes one value, e.g. --tasks 1,2"]}
- {args: [show, lera, --bogus], message: ["lera-flow show: error: unrecognized arguments: --bogus"]}
