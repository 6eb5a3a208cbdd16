from cplace.cli import main

raise SystemExit(main())
