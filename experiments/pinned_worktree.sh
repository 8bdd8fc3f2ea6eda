# Sourced by the experiments/ scripts: `pinned_worktree COMMIT DIR` makes DIR a worktree of this
# repository detached at COMMIT, with its own venv and the package installed there, unless DIR already has
# one (marked installed), so that runs started from a commit keep its code while main moves on. It sets `root` to the
# repository's top folder (where the scripts write their runs).
root=$(git -C "$(dirname "${BASH_SOURCE[0]}")" rev-parse --show-toplevel) || exit 1

pinned_worktree() {
  local dir=$2
  [ -f "$dir/.venv/poet-installed" ] && return 0
  mkdir -p "$(dirname "$dir")"
  # One maker at a time: two lanes started together both find no worktree and would both make it.
  ( flock 9 && make_pinned_worktree "$1" "$dir" ) 9> "$dir.lock"
}

make_pinned_worktree() {
  local commit=$1 dir=$2 done=$2/.venv/poet-installed
  [ -f "$done" ] && return 0
  if [ ! -d "$dir" ]; then
    git -C "$root" worktree add --detach "$dir" "$commit" || return 1
  fi
  # A venv without the mark may be one whose install a stopped machine cut short: it counts once the package
  # imports from it (a venv in use is never removed), else the install runs again into it.
  if [ -x "$dir/.venv/bin/python" ] && (cd "$dir" && .venv/bin/python -c "import poet.cli, envs, policies._forward" 2>/dev/null); then
    touch "$done"; return 0
  fi
  (cd "$dir" && python3 -m venv .venv && . .venv/bin/activate && pip install -q -e .) || return 1
  touch "$done"
}

# `run_finished PIN RUN`: the run at RUN has trained to its budget (`poet status`, by the code at PIN).
run_finished() {
  [ -f "$2/run.json" ] && (cd "$1" && . .venv/bin/activate && poet status "$2" 2>/dev/null | grep -q "^all 1 run(s) finished")
}
# `pinned_train PIN RUN ALGORITHM ARG...`: unless the run at RUN has finished, trains it with the code at PIN
# (`poet run ALGORITHM ARG... --out RUN`, on one core without Ray), resuming it if it has started; its log is
# RUN.log. Relative paths in ARG are the pin's.
pinned_train() {
  local pin=$1 run=$2 algorithm=$3; shift 3
  run_finished "$pin" "$run" && return 0
  mkdir -p "$(dirname "$run")"
  (cd "$pin" && . .venv/bin/activate
   if [ -f "$run/run.json" ]; then
     poet run "$algorithm" --out "$run" --resume --local --no-progress >> "$run.log" 2>&1
   else
     poet run "$algorithm" "$@" --out "$run" --local --no-progress > "$run.log" 2>&1
   fi)
}
# `pinned_final_test PIN RUN`: the run's final test with the code at PIN, unless it has one.
pinned_final_test() {
  [ -f "$2/final_test.csv" ] || (cd "$1" && . .venv/bin/activate && poet final-test "$2" --local >> "$2.log" 2>&1)
}
