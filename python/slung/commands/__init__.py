"""The subcommands of ``slung``, one module each: ``NAME`` is the command's name,
``add_parser(subparsers)`` declares it and sets ``func`` (``func(args) -> exit status``)."""
