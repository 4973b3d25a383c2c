from waiterbt.cli import main

raise SystemExit(main())
