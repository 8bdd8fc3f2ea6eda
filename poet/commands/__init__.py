"""What the commands do beyond training a run, each module the back-end of one command of ``poet.cli``:
``evaluate`` (``poet evaluate``), ``render`` (``poet render``), ``robustness``, ``bench``, ``sweep`` and
``poet status``, ``final_tests`` (``poet final-test``) and ``report``."""
