#!/usr/bin/env bash
# The version is the same everywhere a person reads it: CMake's project version, the changelog's
# newest entry, Debian's changelog's, the AppStream metainfo's newest release.
#   check_release.sh SOURCE_DIR VERSION
set -euo pipefail
source=$1 version=$2
changelog=$(grep -m1 -E '^## \[[0-9]' "$source/CHANGELOG.md" | sed -E 's/^## \[([^]]+)\].*/\1/')
[ "$changelog" = "$version" ] || { echo "CHANGELOG.md's newest entry is $changelog, the project is $version" >&2; exit 1; }
metainfo=$(grep -m1 -o '<release version="[^"]*"' "$source/packaging/io.github.colav.Studio.metainfo.xml" | cut -d'"' -f2)
[ "$metainfo" = "$version" ] || { echo "the metainfo's newest release is $metainfo, the project is $version" >&2; exit 1; }
debian=$(head -1 "$source/packaging/changelog.Debian" | sed -E 's/^colav \(([^)]+)\).*/\1/')
[ "$debian" = "$version" ] || { echo "packaging/changelog.Debian's newest entry is $debian, the project is $version" >&2; exit 1; }
echo "version $version: CHANGELOG.md, changelog.Debian and the metainfo agree"
