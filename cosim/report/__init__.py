"""What a reader opens: self-contained HTML reports of runs and studies (``html``) and the
mechanism animated from a recorded run (``animate``)."""
