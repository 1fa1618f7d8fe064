from cfddem.cli import main

raise SystemExit(main())
