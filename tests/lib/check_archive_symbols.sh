#!/usr/bin/env bash
# fsmh — check that a static archive has no heap, exception, RTTI or mutable
# static data references (docs/design.md: lib is "no heap, no exceptions, no RTTI,
# no OS"; "no statics, no globals").
#
# usage: check_archive_symbols.sh [options] NM OBJDUMP ARCHIVE
#
#   --strict-sections  also fail on non-empty writable sections (.data*, .bss*,
#                      .tdata*, .tbss*; .data.rel.ro is read-only after
#                      relocation and allowed) even when no symbol names the
#                      data; without it they are reported as WARNING lines
#   --sanitized        the archive was built with -fsanitize=...: ignore the
#                      instrumentation's own symbols and sections
#                      (__asan_*, __ubsan_*, their priority-99 module
#                      constructors in .init_array.00099/.fini_array.00099, and
#                      the writable sections, which hold their metadata)
#   --allow-placement-new
#                      a definition of the non-allocating placement forms
#                      operator new(size_t, void*) / operator new[](size_t, void*)
#                      (_ZnwmPv, _ZnamPv: the inline functions of <new>, out of
#                      line at -O0) is not a new-delete violation; for the C
#                      ABI's adapter, which constructs a controller in the
#                      caller's memory (c_api/). Any other operator new/delete,
#                      and any reference to placement new, still is.
#   --expect CATEGORY  self-test mode (repeatable): succeed only if the check
#                      fails AND reports every CATEGORY given; used to prove on
#                      deliberately bad fixtures that this script can fail
#
# Categories: heap, new-delete, exceptions, rtti, mutable-data, static-init,
#             mutable-section (the latter fatal only with --strict-sections).
#
# What is checked, per archive member:
#   raw `nm -A -P` (mangled names):
#     heap         malloc calloc realloc free aligned_alloc posix_memalign memalign
#                  valloc pvalloc strdup strndup
#     new-delete   _Znw* _Zna* (operator new/new[]), _Zdl* _Zda* (delete/delete[])
#     exceptions   __cxa_* (throw, allocate_exception, begin_catch, ...), __gxx_personality*,
#                  _Unwind_*, std::__throw_*, std::terminate
#     static-init  __cxa_guard_*, __cxa_atexit, __cxa_thread_atexit
#     rtti         _ZTI* (typeinfo), _ZTS* (typeinfo name), _ZTV* (vtable)
#     mutable-data defined symbols of type B b G g S s C (.bss/common), and D d V v u
#                  in a writable section (.data, not .data.rel.ro);
#                  V v u (weak/unique objects) when `objdump -t` puts them in a
#                  writable section. Read-only R r is fine.
#   demangled `nm -C -A`: "operator new", "operator delete", "typeinfo",
#     "vtable for", __cxa_throw, __cxa_allocate_exception, __gxx_personality and
#     malloc/calloc/realloc/free as whole words, in case a name hides from the
#     raw patterns.
#   `objdump -h`: non-empty .init_array/.ctors/.fini_array/.dtors (static-init),
#     non-empty writable sections (mutable-section).
#
# Exit status: 0 clean (or, with --expect, the expected failure happened),
# 1 violations (or, with --expect, the expected failure did not happen),
# 2 usage or tool error (never a pass).
set -u -o pipefail

usage() {
    echo "usage: $0 [--strict-sections] [--sanitized] [--allow-placement-new] [--expect CATEGORY]... NM OBJDUMP ARCHIVE" >&2
    exit 2
}

strict=0
sanitized=0
placement=0
expects=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --strict-sections) strict=1 ;;
        --sanitized) sanitized=1 ;;
        --allow-placement-new) placement=1 ;;
        --expect)
            [[ $# -ge 2 ]] || usage
            expects+=("$2")
            shift
            ;;
        --) shift; break ;;
        -*) usage ;;
        *) break ;;
    esac
    shift
done
[[ $# -eq 3 ]] || usage
NM=$1
OBJDUMP=$2
ARCHIVE=$3

if [[ ! -f "$ARCHIVE" ]]; then
    echo "check_archive_symbols: no such archive: $ARCHIVE" >&2
    exit 2
fi
for tool in "$NM" "$OBJDUMP"; do
    if ! command -v "$tool" >/dev/null 2>&1; then
        echo "check_archive_symbols: tool not found: $tool" >&2
        exit 2
    fi
done

if ! raw=$("$NM" -A -P "$ARCHIVE" 2>/dev/null); then
    echo "check_archive_symbols: '$NM -A -P $ARCHIVE' failed" >&2
    exit 2
fi
if ! demangled=$("$NM" -C -A "$ARCHIVE" 2>/dev/null); then
    echo "check_archive_symbols: '$NM -C -A $ARCHIVE' failed" >&2
    exit 2
fi
if ! symtab=$("$OBJDUMP" -t "$ARCHIVE" 2>/dev/null); then
    echo "check_archive_symbols: '$OBJDUMP -t $ARCHIVE' failed" >&2
    exit 2
fi
if ! headers=$("$OBJDUMP" -h "$ARCHIVE" 2>/dev/null); then
    echo "check_archive_symbols: '$OBJDUMP -h $ARCHIVE' failed" >&2
    exit 2
fi

# An archive without a single defined symbol would pass vacuously: refuse it.
defined_count=$(awk '$3 ~ /^[TtWwRrDdBbVvu]$/ { n++ } END { print n + 0 }' <<<"$raw")
if [[ "$defined_count" -eq 0 ]]; then
    echo "check_archive_symbols: no defined symbols in $ARCHIVE (empty archive or unreadable output)" >&2
    exit 2
fi

sanitizer_symbol='^(__asan|___asan|__ubsan|__sanitizer|__lsan|__tsan|__msan|__hwasan|_sub_I_00099_|_sub_D_00099_|_GLOBAL__sub_I_00099_|_GLOBAL__sub_D_00099_|\.L)'

declare -A seen=()
violations=()
warnings=()
found_categories=" "

add() {  # category member detail [key]: one report per category, member and key
    local key="$1|$2|${4:-$3}"
    [[ -n "${seen[$key]+x}" ]] && return 0
    seen[$key]=1
    violations+=("VIOLATION $1: $2: $3")
    [[ "$found_categories" == *" $1 "* ]] || found_categories+="$1 "
}

warn() {
    warnings+=("WARNING $1: $2: $3")
}

# Writable sections per member, to classify weak/unique objects (V v u).
declare -A writable_sym=()
member=""
while IFS= read -r line; do
    if [[ "$line" =~ ^([^[:space:]]+):[[:space:]]+file\ format ]]; then
        member=${BASH_REMATCH[1]}
        continue
    fi
    # "<value> <flags...> <section>\t<size> <name>"
    if [[ "$line" =~ ^[0-9a-fA-F]+[[:space:]].*[[:space:]]([^[:space:]]+)$'\t'[0-9a-fA-F]+[[:space:]]+(.+)$ ]]; then
        sect=${BASH_REMATCH[1]}
        name=${BASH_REMATCH[2]}
        if [[ "$sect" =~ ^\.(data|bss|tdata|tbss|sdata|sbss)(\.|$) && ! "$sect" =~ ^\.data\.rel\.ro ]]; then
            writable_sym["$member|$name"]=$sect
        fi
    fi
done <<<"$symtab"

member_of() {  # "archive[member]:" -> member
    local f=$1
    f=${f%:}
    if [[ "$f" =~ \[([^]]+)\]$ ]]; then
        echo "${BASH_REMATCH[1]}"
    else
        echo "$f"
    fi
}

demangle() { c++filt -- "$1" 2>/dev/null || echo "$1"; }

# ---- raw (mangled) names ------------------------------------------------
skipped=0
placements=0
while read -r file name type _rest; do
    [[ -n "${name:-}" && -n "${type:-}" ]] || continue
    if [[ $sanitized -eq 1 && "$name" =~ $sanitizer_symbol ]]; then
        skipped=$((skipped + 1))
        continue
    fi
    m=$(member_of "$file")
    cat=""
    extra=""
    if [[ $placement -eq 1 && "$name" =~ ^_Zn[wa][mj]Pv$ && "$type" != "U" ]]; then
        placements=$((placements + 1))
        continue
    fi
    if [[ "$name" =~ ^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign|valloc|pvalloc|strdup|strndup)$ ]]; then
        cat=heap
    elif [[ "$name" =~ ^_Z(nw|na|dl|da) ]]; then
        cat=new-delete
    elif [[ "$name" =~ ^__cxa_(guard_|atexit|thread_atexit) ]]; then
        cat=static-init
    elif [[ "$name" =~ ^(__cxa_|__gxx_personality|_Unwind_|_ZSt[0-9]+__throw_|_ZSt9terminatev) ]]; then
        cat=exceptions
    elif [[ "$name" =~ ^_ZT[ISV] ]]; then
        cat=rtti
    fi
    if [[ -n "$cat" ]]; then
        dn=$(demangle "$name")
        add "$cat" "$m" "$dn [$name, nm type $type]" "$dn"
    fi
    case "$type" in
        B | b | G | g | S | s | C)
            add mutable-data "$m" "$(demangle "$name") [$name, nm type $type]"
            ;;
        D | d | V | v | u)
            # Data symbols count only in a writable section: a constant table
            # with relocations lives in .data.rel.ro (read-only after relocation).
            if [[ -n "${writable_sym["$m|$name"]+x}" ]]; then
                add mutable-data "$m" "$(demangle "$name") [$name, nm type $type] in ${writable_sym["$m|$name"]}"
            fi
            ;;
    esac
done <<<"$raw"

# ---- demangled names (nm -C): "archive:member:[value] type name..." -----------
while IFS= read -r line; do
    [[ -n "$line" ]] || continue
    # Drop "archive:member:" then an optional value, then the type letter.
    if [[ "$line" == "$ARCHIVE:"* ]]; then
        rest=${line#"$ARCHIVE":}
    else
        rest=${line#*.a:}
    fi
    m=${rest%%:*}
    rest=${rest#*:}
    if [[ "$rest" =~ ^[[:space:]]*[0-9a-fA-F]*[[:space:]]+([A-Za-z?-])[[:space:]]+(.*)$ ]]; then
        type=${BASH_REMATCH[1]}
        name=${BASH_REMATCH[2]}
    else
        continue
    fi
    if [[ $sanitized -eq 1 && "$name" =~ $sanitizer_symbol ]]; then
        continue
    fi
    what="$name [nm -C type $type]"
    if [[ $placement -eq 1 && "$type" != "U" && "$name" =~ ^operator\ new(\[\])?\(unsigned\ (long|int),\ void\*\)$ ]]; then
        continue
    fi
    # (the key is the demangled name: what the raw pass reported is not repeated)
    if [[ "$name" =~ operator\ (new|delete) ]]; then
        add new-delete "$m" "$what" "$name"
    elif [[ "$name" =~ (typeinfo|vtable\ for) ]]; then
        add rtti "$m" "$what" "$name"
    elif [[ "$name" =~ (__cxa_throw|__cxa_allocate_exception|__gxx_personality) ]]; then
        add exceptions "$m" "$what" "$name"
    elif [[ "$name" =~ (^|[^A-Za-z0-9_])(malloc|calloc|realloc|free)([^A-Za-z0-9_]|$) ]]; then
        add heap "$m" "$what" "$name"
    fi
done <<<"$demangled"

# ---- sections ----------------------------------------------------------
member=""
while IFS= read -r line; do
    if [[ "$line" =~ ^([^[:space:]]+):[[:space:]]+file\ format ]]; then
        member=${BASH_REMATCH[1]}
        continue
    fi
    if [[ "$line" =~ ^[[:space:]]*[0-9]+[[:space:]]+([^[:space:]]+)[[:space:]]+([0-9a-fA-F]+)[[:space:]] ]]; then
        sect=${BASH_REMATCH[1]}
        size=${BASH_REMATCH[2]}
        [[ "$size" =~ ^0+$ ]] && continue
        if [[ "$sect" =~ ^\.(init_array|ctors|fini_array|dtors)(\.|$) ]]; then
            # ASan/UBSan register each module from priority-99 constructors.
            [[ $sanitized -eq 1 && "$sect" =~ ^\.(init|fini)_array\.00099$ ]] && continue
            add static-init "$member" "section $sect, 0x$size bytes (static constructors/destructors)"
        elif [[ "$sect" =~ ^\.(data|bss|tdata|tbss|sdata|sbss)(\.|$) && ! "$sect" =~ ^\.data\.rel\.ro ]]; then
            detail="section $sect, 0x$size bytes (writable; the data need not have a symbol)"
            if [[ $strict -eq 1 && $sanitized -eq 0 ]]; then
                add mutable-section "$member" "$detail"
            elif [[ $sanitized -eq 0 ]]; then
                warn mutable-section "$member" "$detail; --strict-sections makes this fatal"
            fi
        fi
    fi
done <<<"$headers"

# ---- report ------------------------------------------------------------
members=$(grep -c 'file format' <<<"$headers" || true)
echo "check_archive_symbols: $ARCHIVE: $members member(s), $defined_count defined symbol(s)" \
     "(strict-sections=$strict, sanitized=$sanitized)"
if [[ $sanitized -eq 1 ]]; then
    echo "note: $skipped sanitizer instrumentation symbol(s) ignored"
fi
if [[ $placement -eq 1 ]]; then
    echo "note: $placements definition(s) of placement operator new allowed (--allow-placement-new)"
fi
for w in "${warnings[@]+"${warnings[@]}"}"; do
    echo "$w"
done
for v in "${violations[@]+"${violations[@]}"}"; do
    echo "$v"
done
if [[ ${#violations[@]} -gt 0 ]]; then
    rc=1
    echo "FAIL: ${#violations[@]} violation(s), categories:${found_categories% }"
else
    rc=0
    echo "OK: no heap, exception, RTTI or mutable static data references"
fi

if [[ ${#expects[@]} -eq 0 ]]; then
    exit $rc
fi

# ---- self-test mode: the check must have failed, for the expected reasons.
if [[ $rc -ne 1 ]]; then
    echo "SELF-TEST FAIL: expected the check to fail (categories: ${expects[*]}), but it passed"
    exit 1
fi
missing=()
for e in "${expects[@]}"; do
    [[ "$found_categories" == *" $e "* ]] || missing+=("$e")
done
if [[ ${#missing[@]} -gt 0 ]]; then
    echo "SELF-TEST FAIL: expected categories not reported: ${missing[*]}"
    exit 1
fi
echo "SELF-TEST OK: the check failed as expected (${expects[*]})"
exit 0
