#!/usr/bin/env bash
# Helpers for the tests of processes killed with their supervisor, sourced by their scenarios:
#   shm_held_by PID...    the /dev/shm/fastrtps_* lock files these processes hold (/proc/locks
#                         names each flock's holder pid and the file's inode)
#   wait_gone SECONDS PID...  waits until none of them runs; prints 1 if one still does, else 0
shm_held_by() {
  local p inode
  for p in "$@"; do
    for inode in $(awk -v p="$p" '$5 == p { n = split($6, a, ":"); print a[n] }' /proc/locks | sort -u); do
      find /dev/shm -maxdepth 1 -inum "$inode" -name 'fastrtps_*' 2>/dev/null
    done
  done
}
wait_gone() {
  local s=$1 i p alive=1; shift
  for i in $(seq 1 $((s * 20))); do
    alive=0
    for p in "$@"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && break
    sleep 0.05
  done
  echo $alive
}
