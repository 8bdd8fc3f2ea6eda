# Sourced by the results/*/run.sh scripts: `pinned_worktree COMMIT DIR` makes DIR a worktree of this
# repository detached at COMMIT, with its own venv and the package installed there, unless DIR already has
# one, so that runs started from a commit keep its code while main moves on. It sets `root` to the
# repository's top folder (where the scripts write their runs).
root=$(git -C "$(dirname "${BASH_SOURCE[0]}")" rev-parse --show-toplevel) || exit 1

pinned_worktree() {
  local commit=$1 dir=$2
  [ -d "$dir/.venv" ] && return 0
  if [ ! -d "$dir" ]; then
    git -C "$root" worktree add --detach "$dir" "$commit" || return 1
  fi
  (cd "$dir" && python3 -m venv .venv && . .venv/bin/activate && pip install -q -e .) || return 1
}
