# Shared by the command-line tests (sourced): pass/fail counters and the checks built on them.
# The sourcing script sets $furnace, the command under test.
failures=0 passed=0

pass() { passed=$((passed + 1)); }
fail() {
    echo "FAIL: $*"
    failures=$((failures + 1))
}

# check DESCRIPTION COMMAND...: passes when COMMAND succeeds.
check() {
    local what=$1
    shift
    if "$@"; then pass; else fail "$what"; fi
}

# expect_exit DIR CODE REGEX ARGS...: runs furnace ARGS and checks the exit code, that stderr matches
# REGEX (extended) and that nothing, not even a temporary file, was left in DIR.
expect_exit() {
    local dir=$1 code=$2 regex=$3
    shift 3
    local err got left
    err=$("$furnace" "$@" 2>&1 >/dev/null)
    got=$?
    left=$(ls -A "$dir")
    if [[ $got -ne $code ]] || ! grep -Eq -- "$regex" <<<"$err" || [[ -n $left ]]; then
        fail "furnace $*"
        echo "  exit $got (want $code); output left: '${left}'"
        echo "  stderr: $err"
        echo "  wanted: /$regex/"
        rm -rf "${dir:?}"/* "$dir"/.[!.]* 2>/dev/null
    else
        pass
    fi
}

# edited_scene SCENE FILTER: SCENE through the jq FILTER, its mesh files named in full (they are
# relative to SCENE's folder), so the copy loads from any folder. Writes to stdout.
edited_scene() {
    jq --arg dir "$(dirname "$1")" "$2"' | .shapes |= map(if .file then .file = $dir + "/" + .file else . end)' "$1"
}

# finish: prints the summary line and sets the exit status.
finish() {
    echo "$passed passed, $failures failed"
    [[ $failures -eq 0 ]]
}

# wait_for SECONDS COMMAND...: runs COMMAND every 20 ms until it succeeds; false after SECONDS.
wait_for() {
    local end=$((SECONDS + $1))
    shift
    until "$@"; do
        ((SECONDS >= end)) && return 1
        sleep 0.02
    done
}

# pids_with PATTERN [RANK]: pids of furnace processes whose command line contains PATTERN (a path of
# the calling test's own, so that tests running side by side do not see each other's processes)
# and, given RANK, that mpirun started as that rank.
pids_with() {
    local p
    for p in $(pgrep -f -- "$1"); do
        [[ $(cat "/proc/$p/comm" 2>/dev/null) == furnace ]] || continue
        if [[ -z ${2:-} ]] || tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=$2"; then
            echo "$p"
        fi
    done
}
