# Sourced by the results/*/run.sh scripts: `pinned_worktree COMMIT DIR` makes DIR a worktree of this
# repository detached at COMMIT, with its own venv and the package installed there, unless DIR already has
# one (marked installed), so that runs started from a commit keep its code while main moves on. It sets `root` to the
# repository's top folder (where the scripts write their runs).
root=$(git -C "$(dirname "${BASH_SOURCE[0]}")" rev-parse --show-toplevel) || exit 1

pinned_worktree() {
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
