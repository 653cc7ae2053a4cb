# Sourced by the comparison scripts (run from the repository root): the reference
# tools' virtual environment, and `need_package MODULE SPEC`, which installs SPEC there
# when `import MODULE` fails, and stops the script with a reason where pip cannot.
venv=target/reference-venv
need_package() {
    local module="$1" spec="$2"
    if ! "$venv/bin/python" -c "import $module" 2>/dev/null; then
        echo "installing $spec into $venv"
        python3 -m venv "$venv"
        "$venv/bin/pip" install -q "$spec" || {
            echo "cannot install $spec (no package registry?): no comparison" >&2
            exit 1
        }
    fi
}
