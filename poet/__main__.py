from poet.cli import main

raise SystemExit(main())
