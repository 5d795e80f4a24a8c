<?xml version="1.0" encoding="utf-8"?>
<Policies>
	<Policy id="0" OptimizationMethod="sampling" SamplingType="regular" SamplingBase="zero" SamplingBaseDirection="preferred velocity" SamplingAngle="180" SpeedSamples="5" AngleSamples="19" SamplingRadius="preferred speed" RelaxationTime="0.5">
		<costfunction range="5" name="Moussaid" />
	</Policy>
</Policies>
