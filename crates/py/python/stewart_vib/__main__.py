"""``python -m stewart_vib``: the ``stewart-sweep`` command."""

from stewart_vib._cli import main

if __name__ == "__main__":
    main()
