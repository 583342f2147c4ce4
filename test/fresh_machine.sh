#!/usr/bin/env bash
# fresh_machine.sh: prove that the README's `./trpo test` works on a fresh Debian 12 machine.
# Debootstraps bookworm (minbase) into a temporary folder, puts a clean clone of this
# repository's committed HEAD inside (with ../shared beside it when it exists, as on CI),
# and runs `./trpo test` there through chroot, as root, with a clean environment.
# Not run by CI: it needs root and the network, and takes a while.
#
# Usage: test/fresh_machine.sh [--keep] [--dir PARENT] [--mirror URL]
#   --keep         keep the root folder for inspection (its file systems are unmounted)
#   --dir PARENT   create the temporary folder under PARENT (default /var/tmp)
#   --mirror URL   Debian mirror (default http://deb.debian.org/debian)
# Exit status: that of ./trpo test; 1 when the root could not be prepared.
# shellcheck disable=SC2317  # the clean-up functions are called from a trap
set -euo pipefail
export PATH="/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"

SUITE=bookworm
MIRROR=http://deb.debian.org/debian
SECURITY_MIRROR=http://deb.debian.org/debian-security
KEYRING=/usr/share/keyrings/debian-archive-keyring.gpg
PARENT=/var/tmp
KEEP=0
WORK=""     # the temporary folder: root/ plus logs; the only place this script writes
ROOTFS=""   # WORK/root, the Debian root
T0=$(date +%s)

die() { echo "fresh_machine: $*" >&2; exit 1; }
say() { echo "fresh_machine: $*"; }
# Seconds as 3m07s.
duration() { printf '%dm%02ds' $(($1 / 60)) $(($1 % 60)); }
# Prefixes each line with the time since this script started, so phases can be read off.
stamp() {
  local line now
  while IFS= read -r line; do
    printf -v now '%(%s)T' -1
    printf '[%s] %s\n' "$(duration $((now - T0)))" "$line"
  done
}

while [ $# -gt 0 ]; do
  case "$1" in
    --keep) KEEP=1 ;;
    --dir) [ $# -ge 2 ] || die "--dir needs a folder"; PARENT="$2"; shift ;;
    --mirror) [ $# -ge 2 ] || die "--mirror needs a URL"; MIRROR="$2"; shift ;;
    -h|--help) sed -n '2,12s/^# \{0,1\}//p' "$0"; exit 0 ;;
    *) die "unknown option '$1' (try --help)" ;;
  esac
  shift
done

[ "$(id -u)" -eq 0 ] || die "needs root (debootstrap, mount, chroot)"
[ -d "$PARENT" ] || die "--dir $PARENT is not a folder"
REPO="$(git -C "$(dirname "${BASH_SOURCE[0]}")" rev-parse --show-toplevel)"

# Mount points at or below $1, deepest first (a child's path sorts after its parent's).
mounts_under() { awk -v p="$1" '$2 == p || index($2, p "/") == 1 { print $2 }' /proc/self/mounts | sort -r; }

# Processes whose root directory is inside ROOTFS: everything started in the chroot.
root_pids() {
  local p r
  for p in /proc/[0-9]*; do
    r="$(readlink "$p/root" 2>/dev/null)" || continue
    case "$r" in "$ROOTFS" | "$ROOTFS"/*) echo "${p#/proc/}" ;; esac
  done
}

kill_root_processes() {
  local -a pids
  mapfile -t pids < <(root_pids)
  [ ${#pids[@]} -gt 0 ] || return 0
  say "stopping processes left in the root: ${pids[*]}"
  kill -TERM "${pids[@]}" 2>/dev/null
  for _ in 1 2 3 4 5 6 7 8 9 10; do
    sleep 0.5
    mapfile -t pids < <(root_pids)
    [ ${#pids[@]} -gt 0 ] || return 0
  done
  kill -KILL "${pids[@]}" 2>/dev/null
  sleep 0.5
}

unmount_all() {
  local m
  # Several passes: a point can carry stacked mounts, and a busy one is detached lazily.
  for _ in 1 2 3; do
    for m in $(mounts_under "$WORK"); do
      umount "$m" 2>/dev/null || umount -l "$m" 2>/dev/null || true
    done
  done
}

CHILD=""    # the process group run() waits for
PRINTER=""  # the process that prints ./trpo test's output as it comes
# run OUTPUT CMD...: runs CMD detached (setsid) in the background, its output into
# file OUTPUT, and waits for it. A signal to this script is then handled at once (bash
# defers traps while a foreground command runs), and cleanup can stop CMD's whole group.
run() {
  local s=0 output="$1"
  shift
  setsid -w "$@" > "$output" 2>&1 &
  CHILD=$!
  wait "$CHILD" || s=$?
  CHILD=""
  return "$s"
}

# Stops process group $1 (TERM, then KILL after 5 s) and reaps its leader.
stop_group() {
  kill -TERM -- "-$1" 2>/dev/null || return 0
  for _ in 1 2 3 4 5 6 7 8 9 10; do
    sleep 0.5
    kill -0 -- "-$1" 2>/dev/null || break
  done
  kill -KILL -- "-$1" 2>/dev/null
  wait "$1" 2>/dev/null
}

# Runs on every exit, including errors and signals: stop, unmount, then remove.
cleanup() {
  local status=$?
  trap - EXIT INT TERM HUP
  set +e
  [ -z "$CHILD" ] || stop_group "$CHILD"
  [ -z "$PRINTER" ] || kill "$PRINTER" 2>/dev/null
  if [ -n "$WORK" ]; then
    [ -n "$ROOTFS" ] && kill_root_processes
    unmount_all
    if [ -n "$(mounts_under "$WORK")" ]; then
      # Never rm -rf through a mount: it would delete what the mount shows.
      echo "fresh_machine: still mounted, so NOT removing $WORK:" >&2
      mounts_under "$WORK" >&2
      [ "$status" -ne 0 ] || status=1
    elif [ "$KEEP" -eq 1 ]; then
      say "kept $WORK (root in $ROOTFS, logs beside it)"
    else
      rm -rf --one-file-system "$WORK"
    fi
  fi
  exit "$status"
}
trap cleanup EXIT
trap 'say interrupted; exit 130' INT
trap 'say terminated; exit 143' TERM
trap 'say hung up; exit 129' HUP

# Phase timing: `phase NAME` ends the previous phase and starts NAME.
PHASES=()
PHASE=""
PHASE_T=$T0
phase() {
  local now
  now=$(date +%s)
  [ -z "$PHASE" ] || PHASES+=("$PHASE $(duration $((now - PHASE_T)))")
  PHASE="$1"
  PHASE_T=$now
  [ -z "$PHASE" ] || say "[$(duration $((now - T0)))] $PHASE"
}

phase "host tools"
if ! command -v debootstrap > /dev/null || [ ! -f "$KEYRING" ]; then
  say "installing debootstrap on the host"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    debootstrap debian-archive-keyring > /dev/null
fi

# Canonical path: /proc/*/root and /proc/self/mounts show canonical paths.
WORK="$(cd -P "$(mktemp -d "$PARENT/trpo-fresh.XXXXXX")" && pwd -P)"
case "$WORK" in *[[:space:]]*) die "the folder $WORK contains white space" ;; esac
ROOTFS="$WORK/root"
say "root $ROOTFS, repository $REPO"

phase "debootstrap $SUITE"
if ! run "$WORK/debootstrap.log" \
     debootstrap --variant=minbase --keyring="$KEYRING" "$SUITE" "$ROOTFS" "$MIRROR"; then
  tail -n 20 "$WORK/debootstrap.log" >&2
  die "debootstrap failed (log: $WORK/debootstrap.log, kept with --keep)"
fi

phase "clone"
git clone --quiet --no-hardlinks "$REPO" "$ROOTFS/root/trpo_ros"
say "testing commit $(git -C "$ROOTFS/root/trpo_ros" log -1 --format='%h %s')"
if [ -d "$REPO/../shared" ]; then
  cp -a "$REPO/../shared" "$ROOTFS/root/shared"
fi

phase "configure root"
rm -f "$ROOTFS/etc/apt/sources.list"
cat > "$ROOTFS/etc/apt/sources.list.d/debian.sources" <<EOF
Types: deb
URIs: $MIRROR
Suites: $SUITE $SUITE-updates
Components: main
Signed-By: $KEYRING

Types: deb
URIs: $SECURITY_MIRROR
Suites: $SUITE-security
Components: main
Signed-By: $KEYRING
EOF
# A chroot is not a booted machine: packages must not start their services in it.
printf '#!/bin/sh\nexit 101\n' > "$ROOTFS/usr/sbin/policy-rc.d"
chmod 755 "$ROOTFS/usr/sbin/policy-rc.d"
cp -L /etc/resolv.conf "$ROOTFS/etc/resolv.conf"
[ -s "$ROOTFS/etc/hosts" ] || printf '127.0.0.1\tlocalhost\n::1\t\tlocalhost ip6-localhost ip6-loopback\n' \
  > "$ROOTFS/etc/hosts"

mount -t proc proc "$ROOTFS/proc"
mount -t sysfs -o ro sysfs "$ROOTFS/sys"
# A private tmpfs /dev holding only the nodes a build needs: nothing done inside the root
# can reach the host's /dev.
mount -t tmpfs -o mode=755,nosuid tmpfs "$ROOTFS/dev"
for node in null zero full random urandom tty; do
  : > "$ROOTFS/dev/$node"
  mount --bind "/dev/$node" "$ROOTFS/dev/$node"
done
mkdir "$ROOTFS/dev/pts" "$ROOTFS/dev/shm"
mount -t devpts -o newinstance,ptmxmode=0666,mode=620 devpts "$ROOTFS/dev/pts"
mount -t tmpfs -o mode=1777,nosuid,nodev shm "$ROOTFS/dev/shm"
ln -s pts/ptmx "$ROOTFS/dev/ptmx"
ln -s /proc/self/fd "$ROOTFS/dev/fd"
ln -s /proc/self/fd/0 "$ROOTFS/dev/stdin"
ln -s /proc/self/fd/1 "$ROOTFS/dev/stdout"
ln -s /proc/self/fd/2 "$ROOTFS/dev/stderr"

phase "./trpo test"
# env restores SIGINT, which bash ignores in background jobs: roslaunch stops nodes with it.
mkfifo "$WORK/output"
(stamp | tee "$WORK/trpo_test.log") < "$WORK/output" &
PRINTER=$!
status=0
run "$WORK/output" chroot "$ROOTFS" /usr/bin/env --default-signal=INT,QUIT -i HOME=/root \
  PATH="$PATH" /bin/bash -c 'cd /root/trpo_ros && exec ./trpo test' || status=$?
wait "$PRINTER"
PRINTER=""
phase ""

if [ "$status" -eq 0 ]; then result=PASSED; else result=FAILED; fi
say "phases: $(printf '%s, ' "${PHASES[@]}" | sed 's/, $//')"
say "./trpo test $result (exit $status) on a fresh Debian 12 root; total $(duration $(($(date +%s) - T0)))"
exit "$status"
